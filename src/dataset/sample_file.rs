//! The text of one sample file: `#` label lines, then the trace CSV, and the checks that a file
//! read back is whole and agrees with its manifest line.

use super::Labels;
use crate::rig::GraspPose;
use crate::trace::Trace;

/// What [`super::Dataset::append`] writes always ends in a newline and repeats the manifest's count in
/// a `# count:` line: a file cut short or relabelled by hand fails one of the two.
pub(super) fn check_sample_text(text: &str, labels: &Labels) -> Result<(), String> {
    if labels.count > 2 {
        return Err(format!("count {} is not a class (0, 1 or 2)", labels.count));
    }
    if !text.ends_with('\n') {
        return Err("truncated (no final newline)".into());
    }
    let stated = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# count:"))
        .map(str::trim);
    match stated {
        Some(c) if c == labels.count.to_string() => Ok(()),
        Some(c) => Err(format!(
            "file says count {c:?}, the manifest {}",
            labels.count
        )),
        None => Err("no `# count:` label line".into()),
    }
}

/// The sample file: label comments, then the trace CSV.
pub(super) fn sample_text(trace: &Trace, l: &Labels) -> String {
    let pose = match l.pose.and_then(GraspPose::from_number) {
        Some(p) => format!("{} ({})", p.number(), p.describe()),
        None => "-".into(),
    };
    let seed = l.seed.map_or("-".to_string(), |s| s.to_string());
    let held = l.held.map_or("-".to_string(), |h| h.to_string());
    // Provenance lines only when known, so older samples' files read as before.
    let mut extra = String::new();
    if let Some(o) = l.origin {
        extra.push_str(&format!("# origin: {}\n", o.name()));
    }
    if let Some(o) = l.outcome {
        extra.push_str(&format!("# outcome: {}\n", o.name()));
    }
    if let Some(k) = l.rig_kind {
        extra.push_str(&format!("# rig_kind: {}\n", k.name()));
    }
    if let Some(s) = &l.source {
        extra.push_str(&format!("# source: {}\n", s.replace('\n', " ")));
    }
    format!(
        "# ffpick dataset sample\n# count: {}\n# pose: {pose}\n# object: {}\n# rig: {}\n\
         # timestamp: {}\n# profile_hash: {}\n# seed: {seed}\n# held: {held}\n{extra}{}",
        l.count,
        l.object,
        l.rig.replace('\n', " "),
        l.timestamp,
        l.profile_hash,
        trace.to_csv()
    )
}

/// Index of a sample file name `0007-c1-p3.csv` (also its temporary `.0007-….tmp`).
pub(super) fn file_index(name: &str) -> Option<u32> {
    let name = name.strip_prefix('.').unwrap_or(name);
    let (num, rest) = name.split_once('-')?;
    if !rest.starts_with('c') || num.len() < 4 {
        return None;
    }
    num.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_number_samples() {
        assert_eq!(file_index("0007-c1-p3.csv"), Some(7));
        assert_eq!(file_index(".0012-c0.csv.tmp"), Some(12));
        assert_eq!(file_index("manifest.jsonl"), None);
    }
}
