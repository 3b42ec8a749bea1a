//! A model file must not control allocation or produce a count from nonsense: sizes are bounded
//! before anything is allocated, SVM pairs are unique, and a trace whose features or decisions
//! are not finite is refused (also through `ffpick estimate`).

use ffpick::estimate::Model;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const SHIPPED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/recordings/models/m6-sim.model.json"
);

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("model-files");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped model with `edit` applied, written to `name`.
fn edited(name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(SHIPPED).unwrap()).unwrap();
    edit(&mut v);
    let path = dir().join(name);
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    path
}

fn load_err(path: &Path) -> String {
    match Model::load(path) {
        Ok(_) => panic!("{} was accepted", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_huge_window_is_refused_before_anything_is_allocated() {
    for (name, n) in [
        ("max.json", Value::from(u64::MAX)),
        ("1e11.json", Value::from(100_000_000_000u64)),
        ("2e8.json", Value::from(200_000_000u64)),
    ] {
        let p = edited(name, |v| v["features"]["window_len"] = n.clone());
        let e = load_err(&p);
        assert!(
            e.contains("not a usable model file") && e.contains("window_len"),
            "{name}: {e}"
        );
    }
}

#[test]
fn a_duplicated_svm_pair_is_refused() {
    let p = edited("dup.json", |v| {
        let first = v["svm"]["pairs"][0].clone();
        v["svm"]["pairs"][1] = first;
    });
    let e = load_err(&p);
    assert!(e.contains("appears twice"), "{e}");
}

#[test]
fn a_bad_rate_band_or_repeated_channel_is_refused() {
    for (name, key, edit) in [
        (
            "rate.json",
            "sample_rate_hz",
            Box::new(|v: &mut Value| v["features"]["sample_rate_hz"] = Value::from(1e300))
                as Box<dyn Fn(&mut Value)>,
        ),
        (
            "band.json",
            "band_hz",
            Box::new(|v: &mut Value| v["features"]["band_hz"] = serde_json::json!([20.0, 2.0])),
        ),
        (
            "chan.json",
            "channels",
            Box::new(|v: &mut Value| v["features"]["channels"] = serde_json::json!(["t21", "t21"])),
        ),
    ] {
        let p = edited(name, edit);
        let e = load_err(&p);
        assert!(e.contains(key), "{name}: {e}");
    }
}

#[test]
fn estimate_refuses_a_trace_whose_features_are_not_finite() {
    // Finite samples so large that their in-band spectrum overflows: the decisions would be NaN.
    let mut csv = String::from("t_s,t11,t12,t21,t22,d1,d2\n");
    for k in 0..320 {
        let v = 1.7e308 * (std::f64::consts::TAU * 6.25 * k as f64 * 0.005).sin();
        csv += &format!("{},0,0,{v:e},{v:e},0.3,0.3\n", k as f64 * 0.005);
    }
    let trace = dir().join("huge.csv");
    std::fs::write(&trace, csv).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["estimate", "--model", SHIPPED, "--trace"])
        .arg(&trace)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "printed a count: {stdout}");
    assert!(stderr.contains("not finite"), "{stderr}");
    assert!(!stdout.contains("estimate:"), "{stdout}");
}
