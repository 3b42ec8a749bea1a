//! One file per subcommand: argument struct and `run`.

pub mod bench;
pub mod bin_answers;
pub mod campaign;
pub mod capture;
pub mod check;
pub mod compare;
pub mod dataset;
pub mod estimate;
pub mod first_run;
pub mod logging;
pub mod motion;
pub mod replay;
pub mod report;
pub mod sim;
pub mod sim_cobotta;
pub mod sim_ringing;
pub mod teach;
pub mod train;
pub mod tui;
pub mod tune;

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

/// Ask on the terminal until the answer is a count (`2+` and anything above 2 mean 2).
pub fn ask_count(question: &str) -> Count {
    use std::io::BufRead;
    loop {
        eprint!("{question} 0 / 1 / 2+ (Enter skips, q stops): ");
        let mut line = String::new();
        match std::io::stdin().lock().read_line(&mut line) {
            Ok(0) | Err(_) => return Count::Stop,
            Ok(_) => {}
        }
        match line.trim().trim_end_matches('+') {
            "" => return Count::Skip,
            "q" => return Count::Stop,
            n => match n.parse::<u32>() {
                Ok(n) => return Count::Is(n.min(2)),
                Err(_) => eprintln!("  {:?} is not a count", line.trim()),
            },
        }
    }
}
