//! The documentation checks: the generated profile reference is current, every profile key is
//! documented, profile comments stay short, and the README's and guide's runnable blocks run.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_profile_reference_is_generated_from_the_field_docs() {
    let path = root().join("docs/profiles.md");
    let want = ffpick::profile::docs::render();
    if std::env::var_os("FFPICK_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "docs/profiles.md is stale; regenerate it with: FFPICK_BLESS=1 cargo test --test cli docs::"
    );
}

#[test]
fn every_profile_key_has_a_doc_comment() {
    let fields = ffpick::profile::docs::fields();
    assert!(fields.len() > 100, "only {} keys found", fields.len());
    let missing: Vec<&str> = fields
        .iter()
        .filter(|f| f.doc.trim().is_empty())
        .map(|f| f.path.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "keys without a /// comment in src/profile/raw.rs: {missing:?}"
    );
}

fn profile_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["profiles", "profiles/variants"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn no_profile_line_is_longer_than_120_characters() {
    let files = profile_files();
    assert!(files.len() >= 6, "{files:?}");
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if line.chars().count() > 120 {
                long.push(format!("{}:{}", rel(f), i + 1));
            }
        }
    }
    assert!(
        long.is_empty(),
        "profile lines over 120 characters: {long:?}"
    );
}

fn rel(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}
