//! Writing measured values into a profile's TOML text with `toml_edit`, so every comment and
//! key the technician wrote survives and each new value carries its own one-line source comment.

use crate::profile::SensorOffsets;
use toml_edit::{DocumentMut, InlineTable, Item, Table, value};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatchError {
    #[error("the profile text does not parse as TOML: {0}")]
    Parse(String),
    #[error("the profile has no [{0}] table")]
    NoTable(String),
}

/// One value to set: a dotted table path, a key, the value and its comment.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    pub table: Vec<String>,
    pub key: String,
    pub value: f64,
    pub comment: String,
}

/// Round to 4 significant digits: a measured number is not known better.
pub fn sig4(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = v.abs().log10().floor() as i32 - 3;
    let s = 10f64.powi(-e);
    (v * s).round() / s
}

fn table_mut<'a>(doc: &'a mut DocumentMut, path: &[String]) -> Result<&'a mut Table, PatchError> {
    let mut t = doc.as_table_mut();
    for p in path {
        t = t
            .get_mut(p)
            .and_then(Item::as_table_mut)
            .ok_or_else(|| PatchError::NoTable(path.join(".")))?;
    }
    Ok(t)
}

/// Apply `edits` to `text`.
pub fn apply(text: &str, edits: &[Edit]) -> Result<String, PatchError> {
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e| PatchError::Parse(format!("{e}")))?;
    for e in edits {
        let t = table_mut(&mut doc, &e.table)?;
        t[&e.key] = value(sig4(e.value));
        if let Some(v) = t[&e.key].as_value_mut() {
            v.decor_mut().set_suffix(format!("  # {}", e.comment));
        }
    }
    Ok(doc.to_string())
}

/// Set `[sensor.tare]` to `tare` (replacing any earlier tare), commented with `comment`.
pub fn set_tare(text: &str, tare: &SensorOffsets, comment: &str) -> Result<String, PatchError> {
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e| PatchError::Parse(format!("{e}")))?;
    let sensor = table_mut(&mut doc, &["sensor".to_string()])?;
    let mut t = Table::new();
    for (i, f) in [&tare.finger1, &tare.finger2].into_iter().enumerate() {
        let mut it = InlineTable::new();
        it.insert("t1_deg", sig3(f.t1_deg).into());
        it.insert("t2_deg", sig3(f.t2_deg).into());
        it.insert("d_mm", sig3(f.d_mm).into());
        t[&format!("finger{}", i + 1)] = value(it);
    }
    t.decor_mut().set_prefix(format!("\n# {comment}\n"));
    sensor.insert("tare", Item::Table(t));
    Ok(doc.to_string())
}

/// Round to 0.001: a tare finer than a thousandth of a degree or millimetre is noise.
fn sig3(v: f64) -> f64 {
    // + 0.0 turns a rounded −0.0 into 0.0.
    (v * 1000.0).round() / 1000.0 + 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::ChannelOffsets;

    const TEXT: &str = "# head\n[finger.bar]\nt2_stiffness_nm_per_rad = 4.6e-3  # assumption\n\
                        d_damping_ns_per_m = 0.3 # kept\n\n[sensor]\nperiod_ms = 5.0 # TK-01\n";

    #[test]
    fn values_are_replaced_and_other_comments_survive() {
        let out = apply(
            TEXT,
            &[Edit {
                table: vec!["finger".into(), "bar".into()],
                key: "t2_stiffness_nm_per_rad".into(),
                value: 0.002_760_123,
                comment: "identified 2026-12-24 from r: f 14.2 Hz".into(),
            }],
        )
        .unwrap();
        assert!(out.contains("t2_stiffness_nm_per_rad = 0.00276  # identified 2026-12-24"));
        assert!(out.contains("# head") && out.contains("0.3 # kept") && out.contains("# TK-01"));
        assert!(!out.contains("assumption"));
    }

    #[test]
    fn the_tare_is_a_commented_table_under_sensor() {
        let tare = SensorOffsets {
            finger1: ChannelOffsets::default(),
            finger2: ChannelOffsets {
                t1_deg: 0.40004,
                t2_deg: 0.0,
                d_mm: 0.2,
            },
        };
        let out = set_tare(TEXT, &tare, "identified today").unwrap();
        let p: toml::Value = toml::from_str(&out).unwrap();
        assert_eq!(
            p["sensor"]["tare"]["finger2"]["t1_deg"].as_float(),
            Some(0.4)
        );
        assert!(out.contains("# identified today\n[sensor.tare]"), "{out}");
        assert!(out.contains("period_ms = 5.0 # TK-01"));
        assert!(matches!(
            set_tare("[x]\n", &tare, "c"),
            Err(PatchError::NoTable(_))
        ));
    }
}
