//! A real cell's own data: the COBOTTA profile trains its own model (`m6-cobotta`) on its own
//! samples, refuses the simulation's samples unless told (`--mixed-rigs`), and never touches the
//! sim dataset or model.

use crate::model_rollback::small_dataset;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn train(root: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["train", "--profile"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-cobotta.toml"))
        .args(extra)
        .current_dir(root)
        .output()
        .unwrap()
}

/// Rewrite every manifest line of `dir` as if a COBOTTA cell had recorded it.
fn as_recorded_on_the_arm(dir: &Path) {
    let m = dir.join("manifest.jsonl");
    let text = std::fs::read_to_string(&m).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
        v["rig"] = "cobotta 127.0.0.1:5007".into();
        v["rig_kind"] = "cobotta".into();
        out.push_str(&v.to_string());
        out.push('\n');
    }
    std::fs::write(m, out).unwrap();
}

#[test]
fn training_on_the_cobotta_profile_never_touches_the_sim_dataset_or_model() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("own-cell-data");
    let _ = std::fs::remove_dir_all(&root);
    let sim_ds = small_dataset(&root, "m6-sim", 6, 0);
    let models = root.join("recordings/models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/models/m6-sim.model.json"),
        models.join("m6-sim.model.json"),
    )
    .unwrap();
    let sim_before = snapshot(&sim_ds);
    let model_before = std::fs::read(models.join("m6-sim.model.json")).unwrap();
    let err = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();

    // No samples of its own yet: refused, and the sim dataset is not used instead.
    let out = train(&root, &[]);
    assert!(!out.status.success());
    assert!(
        err(&out).contains("dataset \"m6-cobotta\" not found"),
        "{}",
        err(&out)
    );
    // The simulation's samples, asked for by name: refused unless told.
    let out = train(&root, &["--dataset", "m6-sim"]);
    assert!(!out.status.success());
    let e = err(&out);
    assert!(
        e.contains("dataset m6-sim holds samples 18 from sim, the profile's rig is cobotta")
            && e.contains("--mixed-rigs"),
        "{e}"
    );
    // A dataset with one sim sample among the arm's is refused too.
    let own = small_dataset(&root, "m6-cobotta", 6, 6);
    as_recorded_on_the_arm(&own);
    let m = own.join("manifest.jsonl");
    let mut lines = std::fs::read_to_string(&m).unwrap();
    let sim_line = std::fs::read_to_string(sim_ds.join("manifest.jsonl")).unwrap();
    let first = sim_line.lines().next().unwrap();
    let file = serde_json::from_str::<serde_json::Value>(first).unwrap()["file"]
        .as_str()
        .unwrap()
        .to_string();
    std::fs::copy(sim_ds.join(&file), own.join(&file)).unwrap();
    lines.push_str(first);
    lines.push('\n');
    std::fs::write(&m, &lines).unwrap();
    let out = train(&root, &[]);
    assert!(!out.status.success());
    assert!(
        err(&out).contains("holds samples 18 from cobotta, 1 from sim"),
        "{}",
        err(&out)
    );
    // Told: it trains, into the cell's own model.
    let out = train(&root, &["--mixed-rigs"]);
    assert!(out.status.success(), "{}", err(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("model -> recordings/models/m6-cobotta.model.json"),
        "{stdout}"
    );
    assert!(models.join("m6-cobotta.model.json").is_file());
    assert_eq!(snapshot(&sim_ds), sim_before, "the sim dataset changed");
    assert_eq!(
        std::fs::read(models.join("m6-sim.model.json")).unwrap(),
        model_before,
        "the sim model changed"
    );
    assert!(
        !models.join("history").exists(),
        "the sim model was replaced"
    );
}
