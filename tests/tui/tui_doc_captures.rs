//! The screen captures in the documentation are the snapshot files: every block between
//! `<!-- snapshot: tests/tui/snapshots/<file>.snap -->` and `<!-- /snapshot -->` in README.md
//! and docs/*.md must show exactly the snapshot's screen (fences and quotes aside).

use std::path::{Path, PathBuf};

const OPEN: &str = "<!-- snapshot:";
const CLOSE: &str = "<!-- /snapshot -->";

/// Screen lines: no code fences, no insta quotes, no trailing blanks, no blank edges.
fn screen(lines: &[&str]) -> Vec<String> {
    let mut out: Vec<String> = lines
        .iter()
        .filter(|l| !l.trim_start().starts_with("```"))
        .map(|l| {
            let l = l.trim_end();
            let l = match l.strip_prefix('"').and_then(|l| l.strip_suffix('"')) {
                Some(inner) => inner,
                None => l,
            };
            l.trim_end().to_string()
        })
        .collect();
    while out.first().is_some_and(|l| l.is_empty()) {
        out.remove(0);
    }
    while out.last().is_some_and(|l| l.is_empty()) {
        out.pop();
    }
    out
}

/// The screen of an insta snapshot file (what follows its second `---`).
fn snapshot_screen(text: &str) -> Vec<String> {
    let body = text.lines().skip_while(|l| *l != "---").skip(1);
    let body: Vec<&str> = body.skip_while(|l| *l != "---").skip(1).collect();
    screen(&body)
}

/// Every (snapshot path, captured screen, line number) in one Markdown text; an error for a
/// marker without its end.
fn captures(md: &str) -> Result<Vec<(String, Vec<String>, usize)>, String> {
    let lines: Vec<&str> = md.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(rest) = lines[i].trim().strip_prefix(OPEN) else {
            i += 1;
            continue;
        };
        let path = rest.trim_end_matches("-->").trim().to_string();
        let end = (i + 1..lines.len())
            .find(|&j| lines[j].trim() == CLOSE)
            .ok_or_else(|| format!("line {}: {path} has no {CLOSE}", i + 1))?;
        out.push((path, screen(&lines[i + 1..end]), i + 1));
        i = end + 1;
    }
    Ok(out)
}

fn documents() -> Vec<PathBuf> {
    let mut docs = vec![PathBuf::from("README.md")];
    if let Ok(dir) = std::fs::read_dir("docs") {
        let mut md: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "md"))
            .collect();
        md.sort();
        docs.extend(md);
    }
    docs.into_iter().filter(|p| p.exists()).collect()
}

#[test]
fn the_documented_screen_captures_are_the_snapshots() {
    let mut checked = 0;
    let mut stale = Vec::new();
    for doc in documents() {
        let md = std::fs::read_to_string(&doc).unwrap();
        for (snap, shown, line) in
            captures(&md).unwrap_or_else(|e| panic!("{}: {e}", doc.display()))
        {
            let Ok(text) = std::fs::read_to_string(Path::new(&snap)) else {
                stale.push(format!("{}:{line}: no snapshot file {snap}", doc.display()));
                continue;
            };
            if shown != snapshot_screen(&text) {
                stale.push(format!(
                    "{}:{line}: differs from {snap} (run `python3 docs/tools/refresh_captures.py`)",
                    doc.display()
                ));
            }
            checked += 1;
        }
    }
    assert!(stale.is_empty(), "stale captures:\n{}", stale.join("\n"));
    if checked == 0 {
        eprintln!("no snapshot markers in README.md or docs/*.md yet: nothing to compare");
    }
}

#[test]
fn a_capture_that_differs_by_one_character_is_caught() {
    let snap = "---\nsource: x\nexpression: y\n---\n\"ab  \"\n\"cd\"\n";
    let md = "text\n<!-- snapshot: s.snap -->\n```text\nab\ncd\n```\n<!-- /snapshot -->\n";
    let caps = captures(md).unwrap();
    assert_eq!(caps.len(), 1);
    assert_eq!(caps[0].0, "s.snap");
    assert_eq!(caps[0].1, snapshot_screen(snap));
    let changed = md.replace("cd", "ce");
    assert_ne!(captures(&changed).unwrap()[0].1, snapshot_screen(snap));
    assert!(captures("<!-- snapshot: s.snap -->\nab\n").is_err());
}
