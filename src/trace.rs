//! A recorded window of the six 200 Hz channels (the move-and-stop trace), with a plain CSV form:
//! header `t_s,t11,t12,t21,t22,d1,d2`, one row per sample.

use crate::sensor::{CHANNELS, Sample, channel_index};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trace {
    pub period_s: f64,
    /// Rig time of each row, s.
    pub t: Vec<f64>,
    /// Rows in [`CHANNELS`] order.
    pub rows: Vec<[f64; 6]>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TraceError {
    #[error("line {line}: {reason}")]
    Bad { line: usize, reason: String },
    #[error("trace is empty")]
    Empty,
}

impl Trace {
    pub fn new(period_s: f64) -> Trace {
        Trace {
            period_s,
            ..Trace::default()
        }
    }

    pub fn push(&mut self, s: &Sample) {
        self.t.push(s.t);
        self.rows.push(s.channels());
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    pub fn channel(&self, index: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[index]).collect()
    }

    pub fn channel_by_name(&self, name: &str) -> Option<Vec<f64>> {
        channel_index(name).map(|i| self.channel(i))
    }

    pub fn to_csv(&self) -> String {
        let mut out = format!("t_s,{}\n", CHANNELS.join(","));
        for (t, r) in self.t.iter().zip(&self.rows) {
            out.push_str(&format!(
                "{t:.4},{},{},{},{},{},{}\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ));
        }
        out
    }

    /// Parse the CSV form; lines starting with `#` are comments. The period is taken from the
    /// time column.
    pub fn from_csv(text: &str) -> Result<Trace, TraceError> {
        let mut trace = Trace::default();
        let mut header_seen = false;
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header_seen {
                let expected = format!("t_s,{}", CHANNELS.join(","));
                if line != expected {
                    return Err(TraceError::Bad {
                        line: line_no,
                        reason: format!("expected header `{expected}`"),
                    });
                }
                header_seen = true;
                continue;
            }
            let vals: Result<Vec<f64>, _> =
                line.split(',').map(|v| v.trim().parse::<f64>()).collect();
            let vals = vals.map_err(|e| TraceError::Bad {
                line: line_no,
                reason: e.to_string(),
            })?;
            if vals.len() != 7 {
                return Err(TraceError::Bad {
                    line: line_no,
                    reason: format!("expected 7 finite numbers, got {}", vals.len()),
                });
            }
            if let Some(i) = vals.iter().position(|v| !v.is_finite()) {
                return Err(TraceError::Bad {
                    line: line_no,
                    reason: format!("value {} is {}, not a finite number", i + 1, vals[i]),
                });
            }
            trace.t.push(vals[0]);
            trace
                .rows
                .push([vals[1], vals[2], vals[3], vals[4], vals[5], vals[6]]);
        }
        if trace.rows.len() < 2 {
            return Err(TraceError::Empty);
        }
        let n = trace.t.len();
        trace.period_s = (trace.t[n - 1] - trace.t[0]) / (n - 1) as f64;
        Ok(trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::FingerReading;

    #[test]
    fn csv_round_trip() {
        let mut tr = Trace::new(0.005);
        for k in 0..4 {
            let f = FingerReading {
                t1: 0.1 * k as f64,
                t2: -0.2,
                d: 0.31,
            };
            tr.push(&Sample {
                seq: k,
                t: 0.005 * k as f64,
                fingers: [f, f],
                saturated: 0,
            });
        }
        let back = Trace::from_csv(&tr.to_csv()).unwrap();
        assert_eq!(back.rows, tr.rows);
        assert!((back.period_s - 0.005).abs() < 1e-9);
        assert_eq!(back.channel_by_name("d2").unwrap(), vec![0.31; 4]);
    }

    #[test]
    fn bad_rows_name_their_line() {
        let text = "t_s,t11,t12,t21,t22,d1,d2\n0,0,0,0,0,0.3,0.3\n0.005,0,0,x,0,0.3,0.3\n";
        let err = Trace::from_csv(text).unwrap_err();
        assert!(matches!(err, TraceError::Bad { line: 3, .. }), "{err}");
    }
}
