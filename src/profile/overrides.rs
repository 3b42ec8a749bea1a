//! `--set SECTION.KEY=VALUE`: one profile value changed from the command line, so that a variant
//! of a shipped profile runs (and is recorded) without a copy of the file. The assignment goes
//! into the raw TOML tree, then through the same serde step and `validate()` as a file.

use super::{Profile, ProfileError};

/// Longest assignment accepted, bytes: a key path and one value, not a file.
const MAX_ASSIGNMENT_BYTES: usize = 1024;

impl Profile {
    /// This profile with each `SECTION.KEY=VALUE` of `assignments` applied in order. VALUE is
    /// TOML (`0.6`, `true`, `[10.0, 1.0, 25.0]`, `"bar"`); a bare word is read as a string. The
    /// key may be one the profile leaves out (an optional key), never one the format lacks.
    pub fn with_set(&self, assignments: &[String]) -> Result<Profile, ProfileError> {
        let mut tree = toml::Value::try_from(self.raw()).expect("a checked profile serialises");
        // With no assignment, the profile as it is (validated again, as every result is).
        let mut raw = self.raw().clone();
        for a in assignments {
            apply(&mut tree, a)?;
            // Read back after each one, so a wrong key or type is pinned on its assignment.
            raw = tree
                .clone()
                .try_into()
                .map_err(|e: toml::de::Error| ProfileError::Set {
                    assignment: shortened(a),
                    reason: e.message().trim().to_string(),
                })?;
        }
        raw.validate(&self.source)
    }
}

fn apply(tree: &mut toml::Value, assignment: &str) -> Result<(), ProfileError> {
    let fail = |reason: String| ProfileError::Set {
        assignment: shortened(assignment),
        reason,
    };
    if assignment.len() > MAX_ASSIGNMENT_BYTES {
        return Err(fail(format!("longer than {MAX_ASSIGNMENT_BYTES} bytes")));
    }
    let (path, text) = assignment
        .split_once('=')
        .ok_or_else(|| fail("expected SECTION.KEY=VALUE".into()))?;
    let keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    if keys.len() < 2 || keys.iter().any(|k| k.is_empty()) {
        return Err(fail("expected SECTION.KEY=VALUE".into()));
    }
    let value = parse_value(text.trim()).map_err(fail)?;
    let (last, tables) = keys.split_last().expect("two keys or more");
    let mut at = tree;
    for (i, k) in tables.iter().enumerate() {
        at = at.get_mut(*k).filter(|v| v.is_table()).ok_or_else(|| {
            fail(format!(
                "the profile has no table [{}]",
                keys[..=i].join(".")
            ))
        })?;
    }
    let table = at.as_table_mut().expect("checked to be a table");
    if table.get(*last).is_some_and(toml::Value::is_table) {
        return Err(fail(format!("[{path}] is a table, not a value")));
    }
    table.insert((*last).to_string(), value);
    Ok(())
}

/// The assignment as quoted in a message: one line's worth.
fn shortened(assignment: &str) -> String {
    let short: String = assignment.chars().take(120).collect();
    if short.len() < assignment.len() {
        format!("{short} …")
    } else {
        short
    }
}

/// A TOML value, or the text itself as a string when it is not one (`rule=before_move`).
fn parse_value(text: &str) -> Result<toml::Value, String> {
    if text.is_empty() {
        return Err("no value after `=`".into());
    }
    if text.contains(['\n', '\r']) {
        return Err("one value on one line".into());
    }
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => Ok(t.remove("v").expect("the key just written")),
        Err(_)
            if text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-".contains(c)) =>
        {
            Ok(toml::Value::String(text.to_string()))
        }
        Err(e) => Err(format!("not a TOML value: {}", e.message().trim())),
    }
}
