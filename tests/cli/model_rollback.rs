//! `ffpick train` keeps the model it replaces and `--rollback` puts it back byte for byte; a
//! sample with a reading no sensor gives (`1e160`) is refused by name and the old model stays
//! as it was (issue 39's poisoned-training case).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn crate_path(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A workspace at `root` with dataset `name`: the first `per_class` samples of each class of the
/// shipped M6 sim dataset (small, so training in a debug build takes a moment).
pub fn small_dataset(root: &Path, name: &str, per_class: usize, skip: usize) -> PathBuf {
    let from = crate_path("recordings/datasets/m6-sim");
    let to = root.join("recordings/datasets").join(name);
    std::fs::create_dir_all(&to).unwrap();
    let manifest = std::fs::read_to_string(from.join("manifest.jsonl")).unwrap();
    let mut seen = [0usize; 3];
    let mut kept = String::new();
    for line in manifest.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let k = (v["count"].as_u64().unwrap() as usize).min(2);
        seen[k] += 1;
        if seen[k] <= skip || seen[k] > skip + per_class {
            continue;
        }
        let file = v["file"].as_str().unwrap();
        std::fs::copy(from.join(file), to.join(file)).unwrap();
        kept.push_str(line);
        kept.push('\n');
    }
    std::fs::write(to.join("manifest.jsonl"), kept).unwrap();
    to
}

fn fresh(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    root
}

fn train(root: &Path, dataset: &str, model: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["train", "--dataset", dataset, "--profile"])
        .arg(crate_path("profiles/m6-sim.toml"))
        .arg("--out")
        .arg(model)
        .args(extra)
        .current_dir(root)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn history(model: &Path) -> Vec<String> {
    let dir = model.parent().unwrap().join("history");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn a_sample_reading_1e160_is_refused_by_name_and_the_old_model_is_untouched() {
    let root = fresh("train-1e160");
    let ds = small_dataset(&root, "d", 6, 0);
    let model = root.join("models/m.model.json");
    let out = train(&root, "d", &model, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let before = std::fs::read(&model).unwrap();
    // One cell of one sample's trace (a t22 reading, the 4th value of a data row).
    let victim = "0003-c0.csv";
    let csv = std::fs::read_to_string(ds.join(victim)).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let row = lines.iter().position(|l| l.starts_with("t_s,")).unwrap() + 5;
    let mut cells: Vec<String> = lines[row].split(',').map(String::from).collect();
    cells[4] = "1e160".into();
    lines[row] = cells.join(",");
    std::fs::write(ds.join(victim), lines.join("\n") + "\n").unwrap();

    let out = train(&root, "d", &model, &[]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success(), "trained: {}", text(&out.stdout));
    assert!(stderr.contains(victim), "{stderr}");
    assert!(
        stderr.contains("t22 = 1e160 in row 5 is outside what the sensor can read"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&model).unwrap(), before, "the model changed");
    assert!(history(&model).is_empty(), "{:?}", history(&model));
    let mut left: Vec<_> = std::fs::read_dir(model.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    left.sort();
    // The model and its training note; no temporary file.
    assert_eq!(
        left,
        ["m.model.json", "m.model.train.json"],
        "a temporary file was left"
    );
}

#[test]
fn a_retrain_keeps_the_old_model_and_rollback_restores_it_byte_for_byte() {
    let root = fresh("train-rollback");
    small_dataset(&root, "first", 6, 0);
    small_dataset(&root, "second", 6, 6);
    let model = root.join("models/m.model.json");
    let out = train(&root, "first", &model, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!text(&out.stdout).contains("previous model kept"));
    let first = std::fs::read(&model).unwrap();
    // The same samples train the same bytes: nothing to keep.
    let out = train(&root, "first", &model, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!text(&out.stdout).contains("previous model kept"));
    assert!(history(&model).is_empty(), "{:?}", history(&model));
    assert_eq!(std::fs::read(&model).unwrap(), first);

    let out = train(&root, "second", &model, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("previous model kept -> ") && stdout.contains("history/m.model.1.json"),
        "{stdout}"
    );
    let second = std::fs::read(&model).unwrap();
    assert_ne!(first, second, "two datasets trained the same model");
    assert_eq!(history(&model), ["m.model.1.json"]);

    let out = train(&root, "unused", &model, &["--rollback"]);
    // --dataset conflicts with --rollback: clap refuses it.
    assert!(!out.status.success());
    let rollback = || {
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["train", "--rollback", "--profile"])
            .arg(crate_path("profiles/m6-sim.toml"))
            .arg("--out")
            .arg(&model)
            .current_dir(&root)
            .output()
            .unwrap()
    };
    let out = rollback();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("history/m.model.1.json"),
        "{}",
        text(&out.stdout)
    );
    assert_eq!(std::fs::read(&model).unwrap(), first, "not byte for byte");
    // The model it replaced is set aside, not lost; nothing earlier is left to roll back to.
    assert_eq!(history(&model), ["m.model.rolled-back.1.json"]);
    let aside = model
        .parent()
        .unwrap()
        .join("history/m.model.rolled-back.1.json");
    assert_eq!(std::fs::read(aside).unwrap(), second);
    let out = rollback();
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("no earlier version"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read(&model).unwrap(), first);
}
