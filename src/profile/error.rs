//! Profile errors: the file, and the line and column or the key and value at fault.

use std::path::Path;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error("{}: cannot read: {}", .0.path.display(), .0.error)]
    Io(crate::fsio::FileError),
    /// Syntax errors, unknown keys, missing keys and wrong types (toml's message names the key).
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: {key} = {value}: {rule}")]
    Invalid {
        file: String,
        key: String,
        value: String,
        rule: String,
    },
    /// A `--set` assignment that does not fit the profile's format.
    #[error("--set {assignment}: {reason}")]
    Set { assignment: String, reason: String },
}

impl ProfileError {
    pub(super) fn parse(path: &Path, text: &str, e: &toml::de::Error) -> ProfileError {
        let (line, column) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
        let snippet = text
            .lines()
            .nth(line.saturating_sub(1))
            .unwrap_or("")
            .trim();
        let mut message = e.message().trim().to_string();
        // Name the table too: toml's message has the key but not always where it lives.
        let table = text
            .lines()
            .take(line)
            .filter_map(|l| l.trim().strip_prefix('[').and_then(|r| r.split(']').next()))
            .last();
        if let Some(table) = table {
            message = format!("[{table}] {message}");
        }
        if !snippet.is_empty() {
            // One clear line, not a megabyte of array.
            let short: String = snippet.chars().take(SNIPPET_CHARS).collect();
            let more = if short.len() < snippet.len() {
                " …"
            } else {
                ""
            };
            message = format!("{message} (at `{short}`{more})");
        }
        ProfileError::Parse {
            file: path.display().to_string(),
            line,
            column,
            message,
        }
    }

    /// The offending key, when the error is about one value.
    pub fn key(&self) -> Option<&str> {
        match self {
            ProfileError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// Longest quote of the offending line in a parse error.
const SNIPPET_CHARS: usize = 80;

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    (line, column)
}
