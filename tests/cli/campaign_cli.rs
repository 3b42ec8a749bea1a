//! `ffpick campaign`, `replay` and `report` through the built binary on the simulated rig (a small
//! pile, three tasks, 5-DoF only so no trained model is needed).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ffpick(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run ffpick")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// An empty folder of this name under the test target's temporary directory.
fn fresh_dir(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    root
}

fn small_profile(dir: &Path) -> PathBuf {
    let p = ffpick::profile::Profile::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/m6-sim.toml"
    ))
    .unwrap()
    .edited(|r| {
        if let Some(s) = r.rig.sim.as_mut() {
            s.bolts = 12;
        }
        r.campaign.max_attempts = 2;
    })
    .unwrap();
    let path = dir.join("m6-small.toml");
    std::fs::write(&path, p.to_toml()).unwrap();
    path
}

#[test]
fn campaign_json_replay_and_report_on_the_sim() {
    let root = fresh_dir("campaign-cli");
    let profile = small_profile(&root);
    let out = root.join("rec");
    let (p, o) = (profile.to_str().unwrap(), out.to_str().unwrap());
    let r = ffpick(&[
        "campaign",
        "--profile",
        p,
        "--trials",
        "3",
        "--seed",
        "4",
        "--no-estimation",
        "--jobs",
        "2",
        "--out",
        o,
        "--json",
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let json: serde_json::Value = serde_json::from_str(text(&r.stdout).trim()).unwrap();
    let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
    for k in [
        "trials",
        "success_rate",
        "mean_task_time_s",
        "placed",
        "estimation_accuracy",
        "picks_per_hour",
    ] {
        assert!(json.get(k).is_some(), "{k} missing from {keys:?}");
    }
    assert_eq!(json["trials"], 3);
    let placed = &json["placed"];
    let n = ["one", "zero", "multiple"]
        .iter()
        .map(|k| placed[k].as_u64().unwrap())
        .sum::<u64>();
    assert_eq!(n, 3);
    assert!(json["estimation_accuracy"].is_null());
    assert!(json["mean_task_time_s"].as_f64().unwrap() > 1.0);

    // A clean record replays.
    let r = ffpick(&["replay", o]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(text(&r.stdout).contains("all 3"), "{}", text(&r.stdout));

    // The report prints the row and draws the SVG.
    let svg = root.join("report.svg");
    let r = ffpick(&["report", o, "--svg", svg.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(text(&r.stdout).contains("5-DoF control only"));
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.starts_with("<svg") && drawn.contains("task time"));

    // Tamper with task 1's attempt count of grasp checks: replay names task 1 and fails.
    let tasks = out.join("tasks.jsonl");
    let body = std::fs::read_to_string(&tasks).unwrap();
    let mut lines: Vec<String> = body.lines().map(String::from).collect();
    let at = lines[1].find("\"seed\":").unwrap() + 7;
    let len = lines[1][at..].find(',').unwrap();
    lines[1].replace_range(at..at + len, "12345");
    std::fs::write(&tasks, lines.join("\n") + "\n").unwrap();
    let r = ffpick(&["replay", o]);
    assert!(!r.status.success());
    let err = text(&r.stderr);
    assert!(err.contains("task 1 differs at `seed`"), "{err}");

    // Resuming a complete record runs nothing more and keeps it intact.
    let r = ffpick(&["campaign", "--resume", o, "--json"]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert_eq!(std::fs::read_to_string(&tasks).unwrap().lines().count(), 3);
}

#[test]
fn pile_settles_another_pile_of_the_same_bolts_and_only_in_the_sim() {
    let root = fresh_dir("campaign-cli-pile");
    let profile = small_profile(&root);
    let run = |pile: &str| {
        let out = root.join(format!("pile-{pile}"));
        let mut args = vec!["campaign", "--profile", profile.to_str().unwrap()];
        args.extend(["--trials", "1", "--no-estimation", "--out"]);
        args.push(out.to_str().unwrap());
        if !pile.is_empty() {
            args.extend(["--pile", pile]);
        }
        let r = ffpick(&args);
        assert!(r.status.success(), "{}", text(&r.stderr));
        let stored = ffpick::profile::Profile::load(out.join("profile.toml")).unwrap();
        let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
        (stored.rig().sim.as_ref().unwrap().seed, manifest)
    };
    let (own, manifest) = run("");
    assert_eq!(own, 1);
    assert!(manifest.contains("12 bolts seed 1"), "{manifest}");
    let (other, manifest) = run("7");
    assert_eq!(other, 7);
    assert!(manifest.contains("12 bolts seed 7"), "{manifest}");

    let r = ffpick(&[
        "campaign",
        "--profile",
        "profiles/m6-cobotta.toml",
        "--pile",
        "2",
    ]);
    assert!(!r.status.success());
    let err = text(&r.stderr);
    assert!(
        err.contains("--pile") && err.contains("not a simulated rig"),
        "{err}"
    );
}
