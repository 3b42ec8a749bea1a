//! `ffpick dataset discard` says where the sample went, and `ffpick dataset undo-discard` puts
//! it back: the manifest byte for byte, the file as it was; a capture in between never takes the
//! discarded sample's number.

use crate::model_rollback::small_dataset;
use ffpick::dataset::{DISCARDED_DIR, Dataset, Labels, MANIFEST};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dataset(root: &Path, verb: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["dataset", verb, "--dataset", "d", "--profile"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-sim.toml"))
        .current_dir(root)
        .output()
        .unwrap()
}

fn ok(out: Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn discard_undo_restores_the_manifest_byte_for_byte() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("discard-undo");
    let _ = std::fs::remove_dir_all(&root);
    let dir = small_dataset(&root, "d", 2, 0);
    let manifest = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
    let last: serde_json::Value = serde_json::from_str(manifest.lines().last().unwrap()).unwrap();
    let newest = last["file"].as_str().unwrap().to_string();
    let sample = std::fs::read(dir.join(&newest)).unwrap();

    let said = ok(dataset(&root, "discard"));
    assert!(
        said.contains(&format!(
            "discarded {newest} (2 bolt(s)) from dataset d: moved to "
        )) && said.contains(&format!("{DISCARDED_DIR}/{newest}"))
            && said.contains("undo-discard"),
        "{said}"
    );
    assert!(!dir.join(&newest).exists());
    assert_eq!(
        std::fs::read_to_string(dir.join(MANIFEST))
            .unwrap()
            .lines()
            .count(),
        5
    );
    let said = ok(dataset(&root, "undo-discard"));
    assert!(
        said.contains(&format!("{newest} (2 bolt(s)) is back; 6 samples")),
        "{said}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join(MANIFEST)).unwrap(),
        manifest
    );
    assert_eq!(std::fs::read(dir.join(&newest)).unwrap(), sample);
    let out = dataset(&root, "undo-discard");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("nothing was discarded from dataset d"),
        "{err}"
    );

    // Discard, capture one more, undo: the new sample took the next number, not the discarded
    // one's, and the discarded line comes back after it.
    ok(dataset(&root, "discard"));
    let p = ffpick::profile::Profile::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/m6-sim.toml"
    ))
    .unwrap();
    let mut ds = Dataset::open(root.join("recordings/datasets"), "d").unwrap();
    let tr = ffpick::estimate::synthetic::trace(&p, 1, None, 7);
    let added = ds.append(&tr, &Labels::new(&p, 1, None, "test")).unwrap();
    assert_ne!(added.file, newest);
    // A dataset value that wrote holds the dataset's write lock until it is dropped.
    drop(ds);
    ok(dataset(&root, "undo-discard"));
    let now = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
    let files: Vec<String> = now
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["file"].to_string())
        .collect();
    assert_eq!(files.len(), 7);
    assert_eq!(files[5], format!("{:?}", added.file));
    assert_eq!(files[6], format!("{newest:?}"));
    assert_eq!(
        Dataset::open(root.join("recordings/datasets"), "d")
            .unwrap()
            .len(),
        7
    );
}
