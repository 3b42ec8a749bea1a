//! Replay: rerun every recorded task of a simulated campaign from its seed and compare the new
//! outcome with the stored line, field by field. The first task that differs is named.

use super::{Record, RecordError};
use crate::campaign::{self, CampaignControl, FnSink, Options, RigFactory, TaskRecord};
use crate::counting::CountEstimator;
use serde_json::Value;

#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    pub index: u64,
    /// JSON path of the first differing field, e.g. `attempts[1].checks.after_close`.
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "task {} differs at `{}`: recorded {}, replayed {}",
            self.index, self.field, self.recorded, self.replayed
        )
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReplayVerdict {
    /// Tasks rerun and found identical.
    pub matched: u64,
    pub mismatch: Option<Mismatch>,
}

/// Compare a rerun task with its stored line. `None` if identical.
pub fn compare_line(index: u64, line: &str, rerun: &TaskRecord) -> Option<Mismatch> {
    // Text first: serde_json's float parsing may be an ulp off, its printing is exact.
    let text = serde_json::to_string(rerun).unwrap_or_default();
    if text == line {
        return None;
    }
    let replayed: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
    let recorded: Value = match serde_json::from_str(line) {
        Ok(v) => v,
        Err(e) => {
            return Some(Mismatch {
                index,
                field: String::new(),
                recorded: format!("unreadable line ({e})"),
                replayed: "a task".into(),
            });
        }
    };
    let (field, recorded, replayed) = first_difference(&recorded, &replayed, String::new())
        .unwrap_or_else(|| ("(formatting)".into(), line.into(), text));
    Some(Mismatch {
        index,
        field,
        recorded,
        replayed,
    })
}

fn first_difference(a: &Value, b: &Value, path: String) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            // Walk the rerun's keys in their serialisation order, then any extra recorded keys.
            for (k, vb) in y {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match x.get(k) {
                    Some(va) => {
                        if let Some(d) = first_difference(va, vb, p) {
                            return Some(d);
                        }
                    }
                    None => return Some((p, "(missing)".into(), vb.to_string())),
                }
            }
            x.keys()
                .find(|k| !y.contains_key(*k))
                .map(|k| (format!("{path}.{k}"), x[k].to_string(), "(missing)".into()))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(va, vb, format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            (x.len() != y.len()).then(|| {
                (
                    format!("{path}.len()"),
                    x.len().to_string(),
                    y.len().to_string(),
                )
            })
        }
        _ => (a != b).then(|| (path, a.to_string(), b.to_string())),
    }
}

/// Rerun the record's tasks on fresh rigs from `rig_factory` and check each against its line.
/// Stops at the first mismatch.
pub fn replay(
    record: &Record,
    estimator: Option<&dyn CountEstimator>,
    rig_factory: &RigFactory<'_>,
    jobs: usize,
    control: &CampaignControl,
) -> Result<ReplayVerdict, RecordError> {
    let m = &record.manifest;
    let want = m.model_hash.as_deref();
    if m.estimation {
        let have = estimator.map(|e| e.model_hash());
        if have.as_deref() != want {
            return Err(RecordError::Invalid(format!(
                "the record was made with model {} but the model given is {}",
                want.unwrap_or("(none)"),
                have.as_deref().unwrap_or("(none)")
            )));
        }
    }
    if record.profile.hash() != m.profile_hash {
        return Err(RecordError::Invalid(format!(
            "{}: profile hash {} does not match the manifest's {}",
            record.dir.join(super::PROFILE_FILE).display(),
            record.profile.hash(),
            m.profile_hash
        )));
    }
    let first = m.first_task();
    let mut matched = 0u64;
    let mut mismatch = None;
    let mut sink = FnSink(|rec: &TaskRecord| {
        let line = &record.lines[(rec.index - first) as usize];
        match compare_line(rec.index, line, rec) {
            None => matched += 1,
            Some(d) => {
                mismatch.get_or_insert(d);
                control.stop();
            }
        }
        Ok(())
    });
    let opts = Options {
        jobs,
        first,
        end: Some(first + record.tasks.len() as u64),
    };
    campaign::run(
        &record.profile,
        estimator,
        rig_factory,
        opts,
        control,
        &mut sink,
        &|_, _| {},
    )?;
    Ok(ReplayVerdict { matched, mismatch })
}
