//! `ffpick train` on a dataset that is mostly corrupt: it refuses (non-zero exit), writes no
//! model, and names the skipped files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn copy_dataset(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
        }
    }
}

#[test]
fn training_on_almost_nothing_is_refused_and_writes_nothing() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("train-refuses");
    let _ = std::fs::remove_dir_all(&root);
    let ds = root.join("recordings/datasets/corrupt");
    copy_dataset(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/datasets/m6-sim"),
        &ds,
    );
    // Keep two samples per class, corrupt every other one.
    let manifest = std::fs::read_to_string(ds.join("manifest.jsonl")).unwrap();
    let mut kept = [0; 3];
    let mut corrupted = Vec::new();
    for line in manifest.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let file = v["file"].as_str().unwrap().to_string();
        let k = (v["count"].as_u64().unwrap() as usize).min(2);
        if kept[k] < 2 {
            kept[k] += 1;
        } else {
            std::fs::write(ds.join(&file), "garbage\n").unwrap();
            corrupted.push(file);
        }
    }
    assert_eq!(kept, [2, 2, 2]);
    assert!(corrupted.len() >= 30, "{}", corrupted.len());
    let model = root.join("model.json");
    let train = || {
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["train", "--dataset", "corrupt", "--profile"])
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-sim.toml"))
            .arg("--out")
            .arg(&model)
            .current_dir(&root)
            .output()
            .unwrap()
    };
    let out = train();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "trained: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!model.exists(), "a model was written");
    assert!(stderr.contains("corrupt"), "{stderr}");
    for f in &corrupted {
        assert!(stderr.contains(f.as_str()), "{f} not named: {stderr}");
    }
    // Without the corrupt samples, two per class is still too little to train on.
    let kept_lines: Vec<&str> = manifest
        .lines()
        .filter(|l| !corrupted.iter().any(|f| l.contains(&format!("\"{f}\""))))
        .collect();
    assert_eq!(kept_lines.len(), 6);
    std::fs::write(ds.join("manifest.jsonl"), kept_lines.join("\n") + "\n").unwrap();
    let out = train();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "trained on 6 samples");
    assert!(!model.exists(), "a model was written");
    assert!(stderr.contains("needs at least 5"), "{stderr}");
}
