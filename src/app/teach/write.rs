//! Writing taught values into a new profile: the base profile's text edited with `toml_edit`
//! (its comments and layout kept), each changed key commented `# taught <date>`, shown as a line
//! diff before it is written, and loaded back so what is written passes `ffpick check`.

use crate::app::AppError;
use crate::profile::Profile;
use std::path::Path;
use toml_edit::{Array, DocumentMut, Item, Table, Value};

/// The keys a teach may change, as (table path, key).
const TAUGHT_KEYS: [(&[&str], &str); 10] = [
    (&["rig", "bin"], "center_mm"),
    (&["rig", "bin"], "size_mm"),
    (&["rig", "bin"], "yaw_deg"),
    (&["rig", "output_bin"], "center_mm"),
    (&["rig", "output_bin"], "size_mm"),
    (&["rig", "output_bin"], "yaw_deg"),
    (&["cell"], "home_mm"),
    (&["cell"], "home_rz_deg"),
    (&["safety"], "workspace_min_mm"),
    (&["safety"], "workspace_max_mm"),
];

/// A taught value as written: hundredths of a mm or a degree.
fn round(v: f64) -> f64 {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 { 0.0 } else { r }
}

/// The value of `key` in `table` of a profile's serialised form, if set.
fn lookup<'a>(v: &'a toml::Value, path: &[&str], key: &str) -> Option<&'a toml::Value> {
    let mut t = v;
    for p in path {
        t = t.get(p)?;
    }
    t.get(key)
}

fn to_edit(v: &toml::Value) -> Option<Value> {
    match v {
        toml::Value::Float(f) => Some(Value::from(round(*f))),
        toml::Value::Array(a) => {
            let mut arr = Array::new();
            for x in a {
                arr.push(round(x.as_float()?));
            }
            Some(Value::Array(arr))
        }
        _ => None,
    }
}

fn same(a: Option<&toml::Value>, b: Option<&toml::Value>) -> bool {
    let r = |v: Option<&toml::Value>| {
        v.and_then(to_edit)
            .map(|v| v.to_string().trim().to_string())
    };
    r(a) == r(b)
}

/// `base_text` (the text of `base`) with every taught key of `new` that differs from `base`
/// set and commented `# taught {date}`. Tables the text lacks (`[cell]`) are added.
pub fn edit_text(
    base_text: &str,
    base: &Profile,
    new: &Profile,
    date: &str,
) -> Result<String, AppError> {
    let mut doc: DocumentMut = base_text.parse().map_err(|e: toml_edit::TomlError| {
        AppError::File(crate::fsio::FileError::refused(
            base.source.display().to_string(),
            e.to_string(),
        ))
    })?;
    let old_v = toml::Value::try_from(base.raw()).map_err(|e| io_err(base, e))?;
    let new_v = toml::Value::try_from(new.raw()).map_err(|e| io_err(base, e))?;
    for (path, key) in TAUGHT_KEYS {
        let (a, b) = (lookup(&old_v, path, key), lookup(&new_v, path, key));
        if same(a, b) {
            continue;
        }
        let Some(mut value) = b.and_then(to_edit) else {
            continue;
        };
        value.decor_mut().set_suffix(format!("  # taught {date}"));
        value.decor_mut().set_prefix(" ");
        let mut table: &mut Table = doc.as_table_mut();
        for p in path {
            let item = table.entry(p).or_insert_with(|| {
                let mut t = Table::new();
                t.set_implicit(true);
                Item::Table(t)
            });
            table = item.as_table_mut().ok_or_else(|| {
                AppError::File(crate::fsio::FileError::refused(
                    base.source.display().to_string(),
                    format!("{p} is not a table"),
                ))
            })?;
        }
        table.insert(key, Item::Value(value));
    }
    Ok(doc.to_string())
}

fn io_err(base: &Profile, e: impl std::fmt::Display) -> AppError {
    AppError::File(crate::fsio::FileError::refused(
        base.source.display().to_string(),
        e.to_string(),
    ))
}

/// A line diff of `old` → `new`: changed lines as `- old` / `+ new`, with their line numbers
/// in `new`; unchanged lines left out.
pub fn diff(old: &str, new: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
    // Longest common subsequence table, from the ends (profiles are a few hundred lines).
    let mut l = vec![vec![0u32; b.len() + 1]; a.len() + 1];
    for i in (0..a.len()).rev() {
        for j in (0..b.len()).rev() {
            l[i][j] = if a[i] == b[j] {
                l[i + 1][j + 1] + 1
            } else {
                l[i + 1][j].max(l[i][j + 1])
            };
        }
    }
    let (mut i, mut j, mut out) = (0, 0, String::new());
    while i < a.len() || j < b.len() {
        if i < a.len() && j < b.len() && a[i] == b[j] {
            i += 1;
            j += 1;
        } else if i < a.len() && (j == b.len() || l[i + 1][j] >= l[i][j + 1]) {
            out += &format!("-     {}\n", a[i]);
            i += 1;
        } else {
            out += &format!("+{:>4} {}\n", j + 1, b[j]);
            j += 1;
        }
    }
    out
}

/// Check `text` as a profile at `out`, write it, load it back.
pub fn save(out: &Path, text: &str) -> Result<Profile, AppError> {
    Profile::from_toml(text, out)?;
    std::fs::write(out, text).map_err(|e| AppError::io(out, e))?;
    Ok(Profile::load(out)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::CellSection;

    #[test]
    fn taught_keys_are_set_and_commented_and_the_rest_kept() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-cobotta.toml");
        let text = std::fs::read_to_string(path).unwrap();
        let base = Profile::load(path).unwrap();
        let new = base
            .edited(|r| {
                r.rig.bin.center_mm = [262.123, -48.0, -5.0];
                r.rig.bin.yaw_deg = 4.0;
                r.cell = Some(CellSection {
                    home_mm: Some([250.0, 0.0, 120.0]),
                    ..Default::default()
                });
            })
            .unwrap();
        let edited = edit_text(&text, &base, &new, "2026-12-24").unwrap();
        assert!(
            edited.contains("center_mm = [262.12, -48.0, -5.0]  # taught 2026-12-24"),
            "{edited}"
        );
        assert!(edited.contains("yaw_deg = 4.0  # taught 2026-12-24"));
        assert!(
            edited.contains("[cell]\nhome_mm = [250.0, 0.0, 120.0]  # taught 2026-12-24"),
            "{edited}"
        );
        // Untouched keys keep their lines, comments included; the output bin did not change.
        for key in [
            "size_mm = [90.0, 70.0, 40.0]",
            "center_mm = [250.0, 70.0, 0.0]",
        ] {
            let line = text.lines().find(|l| l.starts_with(key)).unwrap();
            assert!(
                line.contains("# assumption") && edited.contains(line),
                "{line}"
            );
        }
        let d = diff(&text, &edited);
        assert_eq!(d.lines().filter(|l| l.starts_with('+')).count(), 5, "{d}");
        assert_eq!(d.lines().filter(|l| l.starts_with('-')).count(), 2, "{d}");
        let back = Profile::from_toml(&edited, path).unwrap();
        assert_eq!(back.rig().bin.center_mm, [262.12, -48.0, -5.0]);
        assert_eq!(back.cell().home_mm, Some([250.0, 0.0, 120.0]));
    }
}
