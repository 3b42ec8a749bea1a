//! What landed in the output bin after a task on a real rig, as the technician says: a real rig
//! has no ground truth, so a campaign on it is scored by these answers (0 / 1 / 2+), and a task
//! whose answer was skipped or left to the pipeline's own reading is unverified, never a success.

use serde::{Deserialize, Serialize};

/// The output bin after one task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct BinCheck {
    /// Bolts this task put in the output bin: 0, 1 or 2 (two or more).
    pub placed: u32,
    /// The technician counted them; `false`: the pipeline's own reading was accepted unchecked.
    pub verified: bool,
}

/// The technician's answer to "what landed in the output bin?".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinAnswer {
    /// Counted: 0, 1 or 2 (2 = two or more).
    Count(u32),
    /// Enter: the pipeline's own reading, marked unverified.
    Accept,
    /// No answer (Esc, or a script's answers ran out): nothing is recorded, the task is
    /// unverified.
    Skip,
    /// Stop the campaign after this task (unanswered).
    Stop,
}

impl BinAnswer {
    /// Read one typed answer: `0`, `1`, `2`, `2+` (any larger count is 2+), empty = Enter,
    /// `s`/`skip` = skip, `q` = stop; anything else is refused with what was typed (cut short).
    pub fn parse(text: &str) -> Result<BinAnswer, String> {
        let t = text.trim();
        match t {
            "" => return Ok(BinAnswer::Accept),
            "s" | "skip" | "-" => return Ok(BinAnswer::Skip),
            "q" | "stop" => return Ok(BinAnswer::Stop),
            _ => {}
        }
        match t.trim_end_matches('+').parse::<u32>() {
            Ok(n) => Ok(BinAnswer::Count(n.min(2))),
            Err(_) => {
                let shown: String = t.chars().take(40).collect();
                Err(format!(
                    "{shown:?} is not an answer (0, 1, 2+, Enter, s to skip, q to stop)"
                ))
            }
        }
    }

    /// What the record keeps for this answer, given what the pipeline believes it placed.
    pub fn check(self, pipeline_placed: u32) -> Option<BinCheck> {
        match self {
            BinAnswer::Count(n) => Some(BinCheck {
                placed: n.min(2),
                verified: true,
            }),
            BinAnswer::Accept => Some(BinCheck {
                placed: pipeline_placed.min(2),
                verified: false,
            }),
            BinAnswer::Skip | BinAnswer::Stop => None,
        }
    }
}

/// The question, for task `index` (numbered from 0, as in the record) whose pipeline reading is
/// `pipeline_placed`.
pub fn question(index: u64, pipeline_placed: u32) -> String {
    format!(
        "task {index}: what landed in the output bin? 0 / 1 / 2+ (Enter = the pipeline's \
         {pipeline_placed}, unverified; s skips; q stops)"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_parse_and_only_a_count_is_verified() {
        assert_eq!(BinAnswer::parse(" 1 "), Ok(BinAnswer::Count(1)));
        assert_eq!(BinAnswer::parse("2+"), Ok(BinAnswer::Count(2)));
        assert_eq!(BinAnswer::parse("5"), Ok(BinAnswer::Count(2)));
        assert_eq!(BinAnswer::parse(""), Ok(BinAnswer::Accept));
        assert_eq!(BinAnswer::parse("s"), Ok(BinAnswer::Skip));
        assert_eq!(BinAnswer::parse("q"), Ok(BinAnswer::Stop));
        let long = "x".repeat(1000);
        assert!(BinAnswer::parse(&long).unwrap_err().len() < 120);
        assert_eq!(
            BinAnswer::Count(0).check(1),
            Some(BinCheck {
                placed: 0,
                verified: true
            })
        );
        assert_eq!(
            BinAnswer::Accept.check(1),
            Some(BinCheck {
                placed: 1,
                verified: false
            })
        );
        assert_eq!(BinAnswer::Skip.check(1), None);
    }
}
