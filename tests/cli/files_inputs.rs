//! Every kind of outside file — profile, model, trace, sample, dataset manifest, record
//! manifest, `tasks.jsonl`, `labels.jsonl` — replaced by `/dev/zero`, by a FIFO no one writes
//! and by a file one byte over its limit: the command that reads it ends (no hang; run with its
//! data limited to 64 MiB, so a reader that read on would fail) with the path and the reason.

use crate::files_util::*;
use ffpick::fsio::FileKind;
use std::path::{Path, PathBuf};

fn first_sample(root: &Path) -> String {
    manifest_files(root, "D")[0].clone()
}

fn first_trace(root: &Path) -> PathBuf {
    let mut v: Vec<_> = std::fs::read_dir(root.join("R/traces"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    v.sort();
    v[0].clone()
}

/// One input kind: where the file is in a fresh copy, and the command that reads it.
struct Case {
    kind: FileKind,
    file: fn(&Path) -> PathBuf,
    args: fn(&Path) -> Vec<String>,
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            kind: FileKind::Profile,
            file: |r| r.join("p.toml"),
            args: |_| strings(&["check", "p.toml"]),
        },
        Case {
            kind: FileKind::Model,
            file: |r| r.join("m.json"),
            args: |r| {
                let t = first_trace(r).display().to_string();
                strings(&["estimate", "--model", "m.json", "--trace", &t])
            },
        },
        Case {
            kind: FileKind::Trace,
            file: first_trace,
            args: |r| {
                let t = first_trace(r).display().to_string();
                strings(&["estimate", "--model", "m.json", "--trace", &t])
            },
        },
        Case {
            kind: FileKind::Sample,
            file: |r| r.join("recordings/datasets/D").join(first_sample(r)),
            args: |_| {
                strings(&[
                    "train",
                    "--profile",
                    "p.toml",
                    "--dataset",
                    "D",
                    "--out",
                    "o.json",
                ])
            },
        },
        Case {
            kind: FileKind::DatasetManifest,
            file: |r| r.join("recordings/datasets/D/manifest.jsonl"),
            args: |_| {
                strings(&[
                    "train",
                    "--profile",
                    "p.toml",
                    "--dataset",
                    "D",
                    "--out",
                    "o.json",
                ])
            },
        },
        Case {
            kind: FileKind::RecordManifest,
            file: |r| r.join("R/manifest.json"),
            args: |_| strings(&["report", "R"]),
        },
        Case {
            kind: FileKind::Tasks,
            file: |r| r.join("R/tasks.jsonl"),
            args: |_| strings(&["report", "R"]),
        },
        Case {
            kind: FileKind::Labels,
            file: |r| r.join("R/traces/labels.jsonl"),
            args: |_| strings(&["dataset", "add", "--from-campaign", "R", "--dataset", "E"]),
        },
    ]
}

fn refused(case: &Case, how: &str, make: fn(&Path, u64), reason: &str) {
    let root = copy_of(&format!(
        "files-inputs-{}-{how}",
        case.kind.name().replace(' ', "-")
    ));
    // Resolve the file first (some are found by listing what the copy holds).
    let file = (case.file)(&root);
    let args = (case.args)(&root);
    make(&file, case.kind.limit());
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = wait_bounded(spawn_limited(&root, &argv, 64 << 20), 30)
        .unwrap_or_else(|| panic!("{} as {how}: `ffpick {args:?}` hung", case.kind.name()));
    let err = text(&out.stderr);
    assert!(
        !out.status.success(),
        "{} as {how} accepted: {err}",
        case.kind.name()
    );
    let name = file.file_name().unwrap().to_str().unwrap();
    assert!(
        err.contains(name),
        "{} as {how}: path not named: {err}",
        case.kind.name()
    );
    assert!(
        err.contains(reason),
        "{} as {how}: no `{reason}`: {err}",
        case.kind.name()
    );
    assert!(
        err.len() < 2000,
        "{} as {how}: {} bytes of message",
        case.kind.name(),
        err.len()
    );
}

#[test]
fn dev_zero_is_refused_for_every_input_kind() {
    for c in cases() {
        refused(
            &c,
            "dev-zero",
            |p, _| dev_zero(p),
            "a character device, not a regular file",
        );
    }
}

#[test]
fn a_fifo_is_refused_for_every_input_kind() {
    for c in cases() {
        refused(&c, "fifo", |p, _| fifo(p), "a FIFO, not a regular file");
    }
}

#[test]
fn an_oversized_file_is_refused_for_every_input_kind() {
    for c in cases() {
        let limit = c.kind.limit().to_string();
        let root_reason = format!("more than the {limit} a {}", c.kind.name());
        refused(&c, "oversized", oversized, &root_reason);
    }
}
