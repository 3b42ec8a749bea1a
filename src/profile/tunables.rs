//! The numeric keys a technician tunes, read from the profile format itself: every number of
//! `[control]` and `[grasp]` the resolved profile holds, and the estimator's C and gamma. Each
//! comes with its unit (from the key's suffix), the range `validate()` enforces (read from its
//! own refusals, so it cannot drift from the checks) and a soft band around a reference value.

use super::{Profile, ProfileError};

/// Sections whose every numeric key is tunable.
const SECTIONS: [&str; 2] = ["control", "grasp"];
/// Further single keys.
const EXTRA: [&str; 2] = ["estimator.c", "estimator.gamma"];
/// The paper's gains first (Eqs. 1–6), in equation order; the rest follow by section, by name.
const GAINS_FIRST: [&str; 7] = [
    "control.kx",
    "control.ky",
    "control.kz",
    "control.krx",
    "control.krz",
    "control.d_ref_mm",
    "grasp.l2_threshold",
];
/// Values this far (×, ÷) from the reference are plausible without asking.
pub const SOFT_FACTOR: f64 = 10.0;

/// One tunable key.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunable {
    /// `section.name`, as in the TOML file and in error messages.
    pub key: String,
    /// The group it is shown in: "gains (Eqs. 1–6)", "control", "grasp", "estimator".
    pub group: &'static str,
    pub unit: &'static str,
    /// A whole number (cycles, counts).
    pub integer: bool,
}

/// The unit a key's name ends in.
pub fn unit_of(key: &str) -> &'static str {
    let name = key.rsplit('.').next().unwrap_or(key);
    const SUFFIXES: [(&str, &str); 8] = [
        ("_mm_s2", "mm/s²"),
        ("_mm_s", "mm/s"),
        ("_mm", "mm"),
        ("_deg", "°"),
        ("_s", "s"),
        ("_n", "N"),
        ("_cycles", "cycles"),
        ("_bolts", "bolts"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| name.ends_with(s))
        .map_or("", |(_, u)| *u)
}

fn tree(p: &Profile) -> toml::Value {
    toml::Value::try_from(p.raw()).expect("a checked profile serialises")
}

fn lookup<'a>(tree: &'a toml::Value, key: &str) -> Option<&'a toml::Value> {
    let (section, name) = key.split_once('.')?;
    tree.get(section)?.get(name)
}

/// Every tunable key of `p`, the gains first, then by section and name.
pub fn tunables(p: &Profile) -> Vec<Tunable> {
    let t = tree(p);
    let mut keys: Vec<String> = GAINS_FIRST.iter().map(|k| k.to_string()).collect();
    for s in SECTIONS {
        if let Some(table) = t.get(s).and_then(|v| v.as_table()) {
            for (name, v) in table {
                let key = format!("{s}.{name}");
                if (v.is_float() || v.is_integer()) && !keys.contains(&key) {
                    keys.push(key);
                }
            }
        }
    }
    keys.extend(EXTRA.iter().map(|k| k.to_string()));
    keys.into_iter()
        .filter_map(|key| {
            let v = lookup(&t, &key)?;
            let group = if GAINS_FIRST.contains(&key.as_str()) {
                "gains (Eqs. 1–6)"
            } else {
                match key.split('.').next() {
                    Some("control") => "control",
                    Some("grasp") => "grasp",
                    _ => "estimator",
                }
            };
            Some(Tunable {
                unit: unit_of(&key),
                integer: v.is_integer(),
                group,
                key,
            })
        })
        .collect()
}

impl Profile {
    /// The number at `key` (`section.name`), if the resolved profile holds one.
    pub fn number(&self, key: &str) -> Option<f64> {
        let t = tree(self);
        let v = lookup(&t, key)?;
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
    }

    /// Set the number at `key` and validate the whole profile again; on error nothing changes.
    pub fn set_number(&mut self, key: &str, v: f64) -> Result<(), ProfileError> {
        let integer = tunables(self).iter().any(|t| t.key == key && t.integer);
        let text = if integer {
            if v.fract() != 0.0 || !(0.0..=1e15).contains(&v) {
                return Err(ProfileError::Invalid {
                    file: self.source.display().to_string(),
                    key: key.to_string(),
                    value: format!("{v}"),
                    rule: "must be a whole number >= 0".into(),
                });
            }
            format!("{}", v as i64)
        } else if v.is_finite() {
            // Debug keeps a decimal point or an exponent: always a TOML float.
            format!("{v:?}")
        } else {
            return Err(ProfileError::Invalid {
                file: self.source.display().to_string(),
                key: key.to_string(),
                value: format!("{v}"),
                rule: "must be a finite number".into(),
            });
        };
        *self = self.with_set(&[format!("{key}={text}")])?;
        Ok(())
    }

    /// The rule `validate()` holds `key` to, as it words it ("must be > 0", "must be within
    /// 0..=5"), found by offering it values far below and far above; `None` if it takes both.
    pub fn rule_of(&self, key: &str) -> Option<String> {
        let mut rules: Vec<String> = Vec::new();
        let integer = tunables(self).iter().any(|t| t.key == key && t.integer);
        // Whole numbers below 0 are refused before `validate()` sees them.
        let probes = if integer { [0.0, 1e9] } else { [-1e12, 1e12] };
        for probe in probes {
            let mut p = self.clone();
            if let Err(ProfileError::Invalid { key: k, rule, .. }) = p.set_number(key, probe)
                && k == key
                && !rules.contains(&rule)
            {
                rules.push(rule);
            }
        }
        (!rules.is_empty()).then(|| {
            rules
                .iter()
                .map(|r| r.trim_start_matches("must be ").to_string())
                .collect::<Vec<_>>()
                .join(", ")
        })
    }
}

/// The soft band around `reference`: [÷, ×] [`SOFT_FACTOR`] (for 0, ± 1, the step's scale being
/// unknown).
pub fn soft_band(reference: f64) -> (f64, f64) {
    if reference == 0.0 {
        return (-1.0, 1.0);
    }
    let (a, b) = (reference / SOFT_FACTOR, reference * SOFT_FACTOR);
    (a.min(b), a.max(b))
}

/// A nudge step for a value: a tenth of its order of magnitude (0.3 → 0.01, 60 → 1), 1 for
/// whole numbers, 0.01 for 0.
pub fn step_of(v: f64, integer: bool) -> f64 {
    if integer {
        return 1.0;
    }
    if v == 0.0 || !v.is_finite() {
        return 0.01;
    }
    10f64.powi(v.abs().log10().floor() as i32 - 1)
}

/// The format's own words for `key`: the doc comment of its field in `raw.rs`, joined into one
/// line (the same text `docs/profiles.md` is made from).
pub fn doc_of(key: &str) -> Option<String> {
    const RAW: &str = include_str!("raw.rs");
    let (section, name) = key.split_once('.')?;
    let type_name = match section {
        "control" => "ControlSection",
        "grasp" => "GraspSection",
        "estimator" => "EstimatorSection",
        _ => return None,
    };
    let body = RAW.split(&format!("pub struct {type_name} {{")).nth(1)?;
    let body = body.split("\n}").next()?;
    let mut doc: Vec<&str> = Vec::new();
    for line in body.lines().map(str::trim) {
        if let Some(d) = line.strip_prefix("///") {
            doc.push(d.trim());
        } else if line.starts_with(&format!("pub {name}:")) {
            return (!doc.is_empty()).then(|| doc.join(" "));
        } else if line.starts_with("pub ") {
            doc.clear();
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> Profile {
        Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml")).unwrap()
    }

    #[test]
    fn every_number_of_control_and_grasp_is_tunable_gains_first() {
        let p = shipped();
        let t = tunables(&p);
        let keys: Vec<&str> = t.iter().map(|t| t.key.as_str()).collect();
        assert_eq!(keys[..7], GAINS_FIRST);
        for k in [
            "control.kyd",
            "control.approach_speed_mm_s",
            "control.converge_cycles",
            "grasp.close_force_n",
            "estimator.c",
            "estimator.gamma",
        ] {
            assert!(keys.contains(&k), "{k} in {keys:?}");
        }
        let cycles = t
            .iter()
            .find(|t| t.key == "control.converge_cycles")
            .unwrap();
        assert!(cycles.integer);
        assert_eq!(
            p.rule_of("control.converge_cycles").as_deref(),
            Some("within 1..=10000")
        );
        assert_eq!(unit_of("grasp.close_speed_mm_s"), "mm/s");
        assert_eq!(unit_of("grasp.empty_accel_mm_s2"), "mm/s²");
        assert_eq!(unit_of("control.kx"), "");
    }

    #[test]
    fn set_number_validates_and_rule_of_reads_the_validator() {
        let mut p = shipped();
        p.set_number("control.kyd", 0.25).unwrap();
        assert_eq!(p.number("control.kyd"), Some(0.25));
        assert_eq!(p.control().kyd, 0.25);
        assert!(p.set_number("control.kyd", 9.0).is_err());
        assert_eq!(p.number("control.kyd"), Some(0.25));
        assert_eq!(p.rule_of("control.kyd").as_deref(), Some("within 0..=5"));
        assert_eq!(p.rule_of("control.kz").as_deref(), Some("> 0"));
        assert!(p.set_number("control.converge_cycles", 2.5).is_err());
        assert_eq!(soft_band(0.3), (0.03, 3.0));
        assert_eq!(step_of(0.3, false), 0.01);
        assert_eq!(step_of(60.0, false), 1.0);
        assert!(
            doc_of("control.kyd")
                .unwrap()
                .starts_with("mm of hand y per mm of (d1 − d2)")
        );
        assert_eq!(
            doc_of("grasp.lift_mm").as_deref(),
            Some("Lift after closing, mm.")
        );
    }
}
