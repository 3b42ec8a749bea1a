//! One file per subcommand: argument struct and `run`.

pub mod bench;
pub mod bin_answers;
pub mod campaign;
pub mod capture;
pub mod check;
pub mod compare;
pub mod dataset;
pub mod doctor;
pub mod estimate;
pub mod first_run;
pub mod identify;
pub mod logging;
pub mod motion;
pub mod replay;
pub mod report;
pub mod sensors;
pub mod sim;
pub mod sim_cobotta;
pub mod sim_ringing;
pub mod teach;
pub mod train;
pub mod tui;
pub mod tune;
pub mod vs_direct;

/// Load a profile, with the file named in any error.
pub fn load_profile(path: &std::path::Path) -> anyhow::Result<ffpick::profile::Profile> {
    Ok(ffpick::profile::Profile::load(path)?)
}

/// [`load_profile`], then the command line's `--set SECTION.KEY=VALUE` assignments.
pub fn load_profile_set(
    path: &std::path::Path,
    set: &[String],
) -> anyhow::Result<ffpick::profile::Profile> {
    Ok(load_profile(path)?.with_set(set)?)
}

/// A technician's answer to [`ask_count`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    /// 0, 1 or 2 (two or more).
    Is(u32),
    /// Enter: no label for this one.
    Skip,
    /// q, or the end of the input.
    Stop,
}

/// One line of the terminal, at most [`ANSWER_BYTES`] of it kept (the rest of a longer line is
/// read and dropped, so a pasted megabyte costs no memory); `None` at the end of the input.
pub fn read_answer() -> Option<String> {
    use std::io::{BufRead, Read};
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut line = String::new();
    match (&mut input).take(ANSWER_BYTES).read_line(&mut line) {
        Ok(0) | Err(_) => return None,
        Ok(_) => {}
    }
    if !line.ends_with('\n') {
        // Drop the rest of the line in bounded pieces.
        loop {
            let buf = input.fill_buf().ok()?;
            if buf.is_empty() {
                break;
            }
            let (n, done) = match buf.iter().position(|b| *b == b'\n') {
                Some(i) => (i + 1, true),
                None => (buf.len(), false),
            };
            input.consume(n);
            if done {
                break;
            }
        }
    }
    Some(line)
}

/// The longest answer kept from the terminal, bytes.
const ANSWER_BYTES: u64 = 4096;

/// Ask on the terminal until the answer is a count (`2+` and anything above 2 mean 2).
pub fn ask_count(question: &str) -> Count {
    loop {
        eprint!("{question} 0 / 1 / 2+ (Enter skips, q stops): ");
        let Some(line) = read_answer() else {
            return Count::Stop;
        };
        match line.trim().trim_end_matches('+') {
            "" => return Count::Skip,
            "q" => return Count::Stop,
            n => match n.parse::<u32>() {
                Ok(n) => return Count::Is(n.min(2)),
                Err(_) => eprintln!("  {:?} is not a count", ffpick::fsio::quote(line.trim())),
            },
        }
    }
}
