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

#[test]
fn the_readme_is_short_and_tells_no_history() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = text.lines().count();
    assert!(lines <= 300, "README.md has {lines} lines (at most 300)");
    let words: Vec<String> = text
        .split(|c: char| !c.is_alphanumeric())
        .map(str::to_lowercase)
        .filter(|w| ["round", "rounds", "above", "below"].contains(&w.as_str()))
        .collect();
    assert!(
        words.is_empty(),
        "README.md uses {words:?}: say where, with a link"
    );
}

/// The `sh` blocks of a markdown file that a `<!-- runnable -->` line marks.
fn runnable_blocks(markdown: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut lines = markdown.lines();
    while let Some(line) = lines.next() {
        if line.trim() != "<!-- runnable -->" {
            continue;
        }
        let fence = lines.next().unwrap_or_default();
        assert_eq!(
            fence.trim(),
            "```sh",
            "a runnable marker must sit right over a ```sh block"
        );
        let body: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
        blocks.push(body.join("\n"));
    }
    blocks
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// A scratch checkout: the profiles and the shipped datasets and models, nothing written yet.
fn scratch_tree(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ffpick-docs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&root().join("profiles"), &dir.join("profiles"));
    for sub in ["datasets", "models"] {
        copy_dir(
            &root().join("recordings").join(sub),
            &dir.join("recordings").join(sub),
        );
    }
    dir
}

/// Runs every runnable block of `doc`, in order, in one scratch tree, with `ffpick` on the PATH.
fn run_blocks_of(doc: &str) {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    let blocks = runnable_blocks(&text);
    assert!(!blocks.is_empty(), "{doc} has no runnable block");
    let dir = scratch_tree(&doc.replace('/', "-"));
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_ffpick")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for (i, block) in blocks.iter().enumerate() {
        let out = std::process::Command::new("bash")
            .args(["-euo", "pipefail", "-c", block])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{doc}, runnable block {}:\n{block}\nstdout:\n{}\nstderr:\n{}",
            i + 1,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_readmes_runnable_blocks_run_on_the_sim() {
    run_blocks_of("README.md");
}

#[test]
fn the_guides_runnable_blocks_run_on_the_sim() {
    run_blocks_of("docs/guide.md");
}

#[test]
fn a_runnable_marker_picks_only_the_block_under_it() {
    let md = "```sh\nnot this\n```\n<!-- runnable -->\n```sh\na\nb\n```\ntext\n";
    assert_eq!(runnable_blocks(md), vec!["a\nb".to_string()]);
}

/// Every markdown file of the user documentation: the README and `docs/`, recursively.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut files = vec![root().join("README.md")];
    walk(&root().join("docs"), &mut files);
    files.sort();
    files
}

#[test]
fn every_relative_link_in_the_docs_leads_to_a_file() {
    let mut broken = Vec::new();
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (_, rest) in text.match_indices("](").map(|(i, _)| ((), &text[i + 2..])) {
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.contains("://") || target.starts_with('#') || target.contains(' ') {
                continue;
            }
            let path = target.split('#').next().unwrap_or_default();
            if !file.parent().unwrap().join(path).exists() {
                broken.push(format!("{}: {target}", rel(&file)));
            }
        }
    }
    assert!(broken.is_empty(), "links to missing files: {broken:?}");
}
