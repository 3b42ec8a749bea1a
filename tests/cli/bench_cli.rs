//! `ffpick bench --quick --json` on this machine: every measurement is there, finite and
//! positive, every goal says whether it was met, and the simulated task times are a campaign's.
//! The values themselves are this machine's and are not asserted.

use crate::common::run_ok;
use std::process::Command;

#[test]
fn bench_quick_reports_every_measurement() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = run_ok(
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .current_dir(root)
            .args(["bench", "--quick", "--json"]),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("bench JSON");
    assert_eq!(v["quick"], true);
    let entries = v["entries"].as_array().expect("entries");
    let names: Vec<&str> = entries
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    for want in [
        "control step (Eqs. 1-6)",
        "features + prediction, M6",
        "features + prediction, M3",
        "mean simulated task time, M6",
        "mean simulated task time, M3",
        "campaign throughput, M6, 2 job(s)",
        "200-task campaign, 2 jobs (projected)",
        "peak memory",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for e in entries {
        let value = e["value"].as_f64().expect("a number");
        assert!(value.is_finite() && value > 0.0, "{e}");
        assert!(!e["unit"].as_str().unwrap().is_empty(), "{e}");
        // A goal is judged; a plain measurement is not.
        assert_eq!(e["target"].is_null(), e["met"].is_null(), "{e}");
        if !e["met"].is_null() {
            assert!(e["met"].is_boolean(), "{e}");
        }
    }
    for name in [
        "mean simulated task time, M6",
        "mean simulated task time, M3",
    ] {
        let e = entries.iter().find(|e| e["name"] == name).unwrap();
        assert_eq!(e["unit"], "s");
        // Simulated seconds: at least a pick's, at most the profile's task budget.
        let t = e["value"].as_f64().unwrap();
        assert!((4.0..=90.0).contains(&t), "{name}: {t} s");
    }
}
