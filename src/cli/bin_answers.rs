//! The technician's answers to "what landed in the output bin?" after each task of a real-rig
//! campaign: typed at the prompt (stdin), or read from `--answers FILE` for scripts, one answer
//! per line in the prompt's syntax (`0`, `1`, `2+`, an empty line = Enter, `s` skips, `q`
//! stops). When the file or stdin runs out, every further task is skipped (unverified).

use anyhow::Context;
use ffpick::bin_check::{self, BinAnswer};
use ffpick::campaign::Verifier;
use ffpick::pipeline::TaskOutcome;
use std::io::BufRead;
use std::path::Path;
use std::sync::Mutex;

/// Longest answers file read, bytes (a few bytes per task).
const MAX_ANSWERS_BYTES: u64 = 1 << 20;

/// Every answer of `path`, refusing the file at its first line that is not an answer.
pub fn read_file(path: &Path) -> anyhow::Result<Vec<BinAnswer>> {
    use std::io::Read;
    let f = std::fs::File::open(path).with_context(|| format!("open {}", path.display()))?;
    let meta = f.metadata()?;
    anyhow::ensure!(meta.is_file(), "{}: not a regular file", path.display());
    let mut text = String::new();
    f.take(MAX_ANSWERS_BYTES + 1)
        .read_to_string(&mut text)
        .with_context(|| format!("read {}", path.display()))?;
    anyhow::ensure!(
        text.len() as u64 <= MAX_ANSWERS_BYTES,
        "{}: more than {MAX_ANSWERS_BYTES} bytes of answers",
        path.display()
    );
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            BinAnswer::parse(l)
                .map_err(|e| anyhow::anyhow!("{} line {}: {e}", path.display(), i + 1))
        })
        .collect()
}

/// Answers in turn from a list (a script's), echoing each beside its question.
pub fn scripted(answers: Vec<BinAnswer>) -> Box<Verifier> {
    let left = Mutex::new(answers.into_iter());
    Box::new(move |index: u64, o: &TaskOutcome| {
        let q = bin_check::question(index, o.pipeline_placed());
        let a = ffpick::sync::lock(&left).next().unwrap_or(BinAnswer::Skip);
        eprintln!("{q} <- {a:?}");
        a
    })
}

/// Ask on the terminal after every task until the answer is one (end of input: skip).
pub fn prompt() -> Box<Verifier> {
    Box::new(|index: u64, o: &TaskOutcome| {
        let q = bin_check::question(index, o.pipeline_placed());
        loop {
            eprint!("{q}: ");
            let mut line = String::new();
            match std::io::stdin().lock().read_line(&mut line) {
                Ok(0) | Err(_) => return BinAnswer::Skip,
                Ok(_) => {}
            }
            match BinAnswer::parse(&line) {
                Ok(a) => return a,
                Err(e) => eprintln!("  {e}"),
            }
        }
    })
}
