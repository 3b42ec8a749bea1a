//! Every status message of the session, kept whole: the Messages view lists them newest first
//! with time and level; an error also stays in a one-line banner until acknowledged.

use std::collections::VecDeque;
use std::time::{SystemTime, UNIX_EPOCH};

/// Messages kept; older ones go (the tracing log keeps everything).
pub const KEEP: usize = 1000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Error,
}

impl Level {
    pub fn label(self) -> &'static str {
        match self {
            Level::Info => "info",
            Level::Error => "ERROR",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Time of day, UTC, `hh:mm:ss` (as the tracing log stamps it).
    pub at: String,
    pub level: Level,
    pub text: String,
}

/// Where message times come from: the wall clock, or one fixed stamp (snapshot tests).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Stamp {
    #[default]
    Wall,
    Fixed(String),
}

impl Stamp {
    fn now(&self) -> String {
        match self {
            Stamp::Fixed(s) => s.clone(),
            Stamp::Wall => {
                let s = SystemTime::now()
                    .duration_since(UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs())
                    % 86_400;
                format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
            }
        }
    }
}

#[derive(Debug, Clone, Default)]
pub struct MessageLog {
    /// Oldest first.
    entries: VecDeque<Message>,
    pub stamp: Stamp,
    /// The newest error not yet acknowledged (the banner).
    pub banner: Option<Message>,
}

impl MessageLog {
    pub fn push(&mut self, level: Level, text: String) {
        let m = Message {
            at: self.stamp.now(),
            level,
            text,
        };
        if level == Level::Error {
            self.banner = Some(m.clone());
        }
        self.entries.push_back(m);
        while self.entries.len() > KEEP {
            self.entries.pop_front();
        }
    }

    /// Newest first.
    pub fn newest_first(&self) -> impl Iterator<Item = &Message> {
        self.entries.iter().rev()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The technician has read the error: the banner goes (the message stays in the log).
    pub fn acknowledge(&mut self) -> bool {
        self.banner.take().is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_stay_in_the_banner_until_acknowledged_and_in_the_log_after() {
        let mut log = MessageLog {
            stamp: Stamp::Fixed("12:00:00".into()),
            ..MessageLog::default()
        };
        log.push(Level::Error, "rig: no sensor".into());
        log.push(Level::Info, "saved".into());
        assert_eq!(
            log.banner.as_ref().map(|m| m.text.as_str()),
            Some("rig: no sensor")
        );
        assert!(log.acknowledge());
        assert!(!log.acknowledge());
        let texts: Vec<_> = log.newest_first().map(|m| m.text.as_str()).collect();
        assert_eq!(texts, ["saved", "rig: no sensor"]);
        for i in 0..KEEP + 5 {
            log.push(Level::Info, format!("{i}"));
        }
        assert_eq!(log.len(), KEEP);
        assert_eq!(
            log.newest_first().next().unwrap().text,
            format!("{}", KEEP + 4)
        );
    }
}
