//! Saving an edited profile: the file it was loaded from, edited in place of the changed values
//! with `toml_edit`, so every comment and the layout survive.

use super::AppError;
use crate::profile::Profile;
use crate::profile::tunables::tunables;
use std::path::Path;

/// What [`save`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Saved {
    /// Written and loaded back: the profile as it is now read from `path`.
    Written(Box<Profile>),
    /// `path` exists and `overwrite` was not given: nothing written.
    Exists,
}

/// The keys whose values differ between `original` and `edited`, with the edited value.
pub fn changed(original: &Profile, edited: &Profile) -> Vec<(String, f64)> {
    tunables(edited)
        .into_iter()
        .filter_map(|t| {
            let v = edited.number(&t.key)?;
            (original.number(&t.key) != Some(v)).then_some((t.key, v))
        })
        .collect()
}

/// `source`'s text with each of `changes` written in place: the value replaced, its comment
/// and spacing kept; a key the file leaves out is added to its section. `None` if the text is
/// not TOML.
pub fn edit_in_place(
    source: &str,
    changes: &[(String, f64)],
    integers: &[String],
) -> Option<String> {
    let mut doc: toml_edit::DocumentMut = source.parse().ok()?;
    for (key, v) in changes {
        let (section, name) = key.split_once('.')?;
        let mut new = if integers.contains(key) {
            toml_edit::Value::from(*v as i64)
        } else {
            toml_edit::Value::from(*v)
        };
        let table = doc
            .entry(section)
            .or_insert_with(toml_edit::table)
            .as_table_like_mut()?;
        match table.get_mut(name).and_then(|i| i.as_value_mut()) {
            Some(old) => {
                *new.decor_mut() = old.decor().clone();
                *old = new;
            }
            None => {
                table.insert(name, toml_edit::Item::Value(new));
            }
        }
    }
    Some(doc.to_string())
}

/// The text to write for `profile`: its source file with the changed values edited in place,
/// if that reads back as exactly `profile`; otherwise the whole resolved profile under a header.
fn text_for(profile: &Profile) -> String {
    let in_place = || {
        let source = std::fs::read_to_string(&profile.source).ok()?;
        let original = Profile::from_toml(&source, &profile.source).ok()?;
        let integers: Vec<String> = tunables(profile)
            .into_iter()
            .filter(|t| t.integer)
            .map(|t| t.key)
            .collect();
        let text = edit_in_place(&source, &changed(&original, profile), &integers)?;
        let back = Profile::from_toml(&text, &profile.source).ok()?;
        (back.to_toml() == profile.to_toml()).then_some(text)
    };
    in_place().unwrap_or_else(|| {
        format!(
            "# ffpick profile saved by the TUI (edited from {})\n{}",
            profile.source.display(),
            profile.to_toml()
        )
    })
}

/// Write `profile` to `path` (see `text_for`), then load it back, so what is reported saved
/// is a profile that validates.
pub fn save(profile: &Profile, path: &Path, overwrite: bool) -> Result<Saved, AppError> {
    if !overwrite && path.exists() {
        return Ok(Saved::Exists);
    }
    let text = text_for(profile);
    std::fs::write(path, text).map_err(|e| AppError::io(path, e))?;
    Ok(Saved::Written(Box::new(Profile::load(path)?)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_in_place_keeps_comments_and_layout() {
        let src = "# head\n[control]\nkx = 0.02   # taught\nkz = 0.3\n\n[grasp]\nlift_mm = 30.0\n";
        let out = edit_in_place(
            src,
            &[("control.kx".into(), 0.025), ("control.kyd".into(), 0.5)],
            &[],
        )
        .unwrap();
        assert_eq!(
            out,
            "# head\n[control]\nkx = 0.025   # taught\nkz = 0.3\nkyd = 0.5\n\n[grasp]\nlift_mm = 30.0\n"
        );
    }
}
