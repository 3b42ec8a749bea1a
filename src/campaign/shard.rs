//! A share of a campaign's tasks: shard `index` of `count` runs the task indices
//! `[index·T/count, (index+1)·T/count)` of a campaign of `T` trials, so the shards of one
//! campaign are disjoint, cover every task, and differ in size by at most one.

use serde::{Deserialize, Serialize};

/// Shard `index` (0-based) of `count`, and the task range it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
    /// First task index of the shard.
    pub first: u64,
    /// One past its last task index.
    pub end: u64,
}

/// Why `K/N` does not name a shard.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("{0:?} is not a shard: write K/N with 0 ≤ K < N (e.g. 0/4, the first of four)")]
    Syntax(String),
    #[error("shard {index}/{count}: K must be below N (shards are numbered from 0)")]
    OutOfRange { index: u32, count: u32 },
}

impl Shard {
    /// Shard `index` of `count` of a campaign of `trials` tasks.
    pub fn of(index: u32, count: u32, trials: u32) -> Result<Shard, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        let at = |k: u32| k as u64 * trials as u64 / count as u64;
        Ok(Shard {
            index,
            count,
            first: at(index),
            end: at(index + 1),
        })
    }

    /// Parse `K/N` (the form `--shard` takes) for a campaign of `trials` tasks.
    pub fn parse(text: &str, trials: u32) -> Result<Shard, ShardError> {
        let syntax = || ShardError::Syntax(text.chars().take(40).collect());
        let (k, n) = text.split_once('/').ok_or_else(syntax)?;
        let k = k.trim().parse().map_err(|_| syntax())?;
        let n = n.trim().parse().map_err(|_| syntax())?;
        Shard::of(k, n, trials)
    }

    /// Tasks in the shard.
    pub fn len(&self) -> u64 {
        self.end - self.first
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_disjoint_cover_every_task_and_differ_by_at_most_one() {
        for (trials, count) in [(12, 3), (200, 7), (5, 8), (1, 1)] {
            let shards: Vec<Shard> = (0..count)
                .map(|k| Shard::of(k, count, trials).unwrap())
                .collect();
            assert_eq!(shards[0].first, 0);
            assert_eq!(shards.last().unwrap().end, trials as u64);
            for w in shards.windows(2) {
                assert_eq!(w[0].end, w[1].first);
            }
            let lens: Vec<u64> = shards.iter().map(Shard::len).collect();
            assert!(
                lens.iter().max().unwrap() - lens.iter().min().unwrap() <= 1,
                "{lens:?}"
            );
        }
        assert_eq!(
            Shard::parse("1/3", 12).unwrap(),
            Shard {
                index: 1,
                count: 3,
                first: 4,
                end: 8
            }
        );
    }

    #[test]
    fn a_bad_shard_says_how_to_write_one() {
        assert_eq!(
            Shard::parse("3/3", 12),
            Err(ShardError::OutOfRange { index: 3, count: 3 })
        );
        assert_eq!(
            Shard::parse("0/0", 12),
            Err(ShardError::OutOfRange { index: 0, count: 0 })
        );
        assert!(matches!(
            Shard::parse("two", 12),
            Err(ShardError::Syntax(_))
        ));
        assert!(
            Shard::parse("-1/3", 12)
                .unwrap_err()
                .to_string()
                .contains("K/N")
        );
    }
}
