//! A real-rig campaign is scored by the technician: `ffpick campaign --answers FILE` on the
//! cobotta profile against a virtual COBOTTA (the physics-free arm behind it: the answers, not
//! the picks, are under test) records each task's answer, and the Table II row, `ffpick report`
//! and `--json` count only the verified ones — a skipped or Enter-accepted answer is unverified,
//! never a success.

use crate::common::cobotta::serve_kinematic;
use ffpick::hw::virtual_cobotta::FaultPlan;
use std::path::PathBuf;
use std::process::Command;

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn scripted_technician_answers_give_the_table_ii_row_and_a_skip_is_unverified() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cobotta-scored");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let (_server, profile) = serve_kinematic(FaultPlan::default(), |raw| {
        // Short tasks: nothing to pick on the physics-free arm.
        raw.campaign.max_attempts = 1;
        raw.campaign.task_budget_s = 2.0;
        // The client's own watchdog, at the most a profile allows (a shared CI machine).
        raw.safety.watchdog_ms = 50.0;
    });
    let profile_path = root.join("cobotta.toml");
    std::fs::write(&profile_path, profile.to_toml()).unwrap();
    // Task 0: one bolt counted; task 1: none counted; task 2: Enter (the pipeline's reading,
    // unverified); task 3: no line left (skipped, unverified).
    let answers = root.join("answers.txt");
    std::fs::write(&answers, "1\n0\n\n").unwrap();
    let record = root.join("record");
    let out = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["campaign", "--no-estimation", "--trials", "4", "--json"])
        .arg("--profile")
        .arg(&profile_path)
        .arg("--answers")
        .arg(&answers)
        .arg("--out")
        .arg(&record)
        .current_dir(&root)
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    for (task, answer) in [(0, "Count(1)"), (1, "Count(0)"), (2, "Accept"), (3, "Skip")] {
        assert!(
            stderr.contains(&format!("task {task}: what landed in the output bin?"))
                && stderr.contains(&format!("<- {answer}")),
            "task {task}: {stderr}"
        );
    }
    let json: serde_json::Value = serde_json::from_str(text(&out.stdout).trim()).unwrap();
    assert_eq!(json["trials"], 4);
    assert_eq!(json["verified"], 2);
    assert_eq!(json["unverified"], 2);
    assert_eq!(json["success_rate"], 0.5, "{json}");
    assert_eq!(json["placed"]["one"], 1);
    assert_eq!(json["placed"]["zero"], 1);
    assert_eq!(json["placed"]["multiple"], 0);

    // The record keeps each answer; the report reads the same row back.
    let tasks = std::fs::read_to_string(record.join("tasks.jsonl")).unwrap();
    let checks: Vec<serde_json::Value> = tasks
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["bin_check"].clone())
        .collect();
    assert_eq!(
        checks[0],
        serde_json::json!({"placed": 1, "verified": true})
    );
    assert_eq!(
        checks[1],
        serde_json::json!({"placed": 0, "verified": true})
    );
    assert_eq!(checks[2]["verified"], false);
    assert!(checks[3].is_null(), "{}", checks[3]);
    let report = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .arg("report")
        .arg(&record)
        .output()
        .unwrap();
    let said = text(&report.stdout);
    assert!(report.status.success(), "{}", text(&report.stderr));
    assert!(
        said.contains("scored by the technician's count: 2 of 4 tasks; 2 unverified"),
        "{said}"
    );
    assert!(said.contains("50.0 %"), "{said}");
    let again = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["report", "--json"])
        .arg(&record)
        .output()
        .unwrap();
    assert_eq!(text(&again.stdout).trim(), text(&out.stdout).trim());
}
