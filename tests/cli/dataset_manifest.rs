//! A dataset manifest names files inside its own folder only: path traversal, absolute paths,
//! devices and symlinks are reported and never read, and no entry can point discard/rename at a
//! file outside the folder.

use ffpick::dataset::{Dataset, MANIFEST};
use std::path::PathBuf;

/// The shipped dataset's first manifest line, naming `file`.
fn line(file: &str) -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/recordings/datasets/m6-sim/manifest.jsonl"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    v["file"] = serde_json::Value::from(file);
    format!("{v}\n")
}

#[test]
fn manifest_entries_outside_the_folder_are_refused_and_never_read() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dataset-manifest");
    let _ = std::fs::remove_dir_all(&root);
    let ds_dir = root.join("ds");
    std::fs::create_dir_all(&ds_dir).unwrap();
    // A real sample copied from the shipped dataset, and a file beside the dataset folder.
    let sample = "0001-c0.csv";
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/recordings/datasets/m6-sim/0001-c0.csv"
        ),
        ds_dir.join(sample),
    )
    .unwrap();
    std::fs::write(root.join("outside.csv"), "precious").unwrap();
    std::os::unix::fs::symlink("/dev/zero", ds_dir.join("0002-c0.csv")).unwrap();
    // A sparse 17 MiB sample: bigger than any real one, refused after a bounded read.
    std::fs::File::create(ds_dir.join("0003-c0.csv"))
        .unwrap()
        .set_len(17 << 20)
        .unwrap();
    let bad = [
        "../../../../etc/passwd",
        "/dev/zero",
        "../outside.csv",
        ".hidden.csv",
        MANIFEST,
    ];
    let mut text = line(sample);
    for b in bad {
        text += &line(b);
    }
    text += &line("0003-c0.csv");
    text += &line("0002-c0.csv");
    std::fs::write(ds_dir.join(MANIFEST), text).unwrap();

    let ds = Dataset::open(&root, "ds").unwrap();
    let names: Vec<&str> = ds.entries().iter().map(|m| m.file.as_str()).collect();
    // The symlink has a plain name: listed, but refused when read.
    assert_eq!(names, vec![sample, "0003-c0.csv", "0002-c0.csv"]);
    let (traces, report) = ds.load().unwrap();
    assert_eq!(traces.len(), 1);
    for b in bad {
        assert!(
            report
                .skipped
                .iter()
                .any(|s| s.contains(&format!("{b:?}")) && s.contains("not a plain file name")),
            "{b}: {:#?}",
            report.skipped
        );
    }
    assert!(
        report
            .skipped
            .iter()
            .any(|s| s.starts_with("0002-c0.csv") && s.contains("not a regular file")),
        "{:#?}",
        report.skipped
    );
    assert!(
        report
            .skipped
            .iter()
            .any(|s| s.starts_with("0003-c0.csv") && s.contains("more than the 16777216")),
        "{:#?}",
        report.skipped
    );
    // Discarding the newest sample can only ever touch a file in the folder.
    assert_eq!(ds.entries().last().unwrap().file, "0002-c0.csv");
    assert_eq!(
        std::fs::read_to_string(root.join("outside.csv")).unwrap(),
        "precious"
    );
}

#[test]
fn discarding_moves_the_newest_sample_aside_and_keeps_the_rest() {
    use ffpick::app::{AppError, capture};
    use ffpick::dataset::{DISCARDED_DIR, Labels};
    use ffpick::estimate::synthetic;
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dataset-discard");
    let _ = std::fs::remove_dir_all(&root);
    let p = ffpick::profile::Profile::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/m6-sim.toml"
    ))
    .unwrap();
    let mut ds = Dataset::create_or_open(&root, "ds").unwrap();
    for count in [0, 2] {
        let tr = synthetic::trace(&p, count, None, u64::from(count));
        ds.append(&tr, &Labels::new(&p, count, None, "test"))
            .unwrap();
    }
    let kept = std::fs::read(ds.dir().join("0002-c2.csv")).unwrap();
    let first_line = std::fs::read_to_string(ds.dir().join(MANIFEST))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();

    let gone = capture::discard_last(&mut ds).unwrap();
    assert_eq!(
        (gone.meta.file.as_str(), gone.meta.labels.count),
        ("0002-c2.csv", 2)
    );
    assert_eq!(ds.len(), 1);
    assert_eq!(
        std::fs::read_to_string(ds.dir().join(MANIFEST)).unwrap(),
        format!("{first_line}\n")
    );
    assert!(!ds.dir().join("0002-c2.csv").exists());
    assert_eq!(
        std::fs::read(ds.dir().join(DISCARDED_DIR).join("0002-c2.csv")).unwrap(),
        kept
    );
    // The dataset on disk says the same, and a second discard empties it.
    assert_eq!(Dataset::open(&root, "ds").unwrap().len(), 1);
    assert_eq!(
        capture::discard_last(&mut ds).unwrap().meta.file,
        "0001-c0.csv"
    );
    let e = capture::discard_last(&mut ds).unwrap_err();
    assert!(
        matches!(&e, AppError::EmptyDataset(n) if n == "ds"),
        "{e:?}"
    );
}
