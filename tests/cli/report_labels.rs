//! A real rig's record scored by hand: the technician's bin counts give the Table II row and
//! their labels of the move-and-stops give the in-pipeline accuracy in `ffpick report`.

use crate::common;
use ffpick::bin_check::BinCheck;
use ffpick::campaign::TaskRecord;
use ffpick::counting::CountEstimate;
use ffpick::pipeline::{Attempt, AttemptOutcome, PhaseTimes, TaskEnd, TaskOutcome};
use ffpick::profile::Profile;
use ffpick::records::{self, Manifest};
use std::path::PathBuf;
use std::process::Command;

/// A real-rig task (no truth): one measured attempt with estimate `est`, the bin as checked.
fn task(index: u64, est: u32, bin: Option<BinCheck>) -> TaskRecord {
    TaskRecord {
        index,
        outcome: TaskOutcome {
            seed: index,
            end: TaskEnd::Placed,
            time_s: 20.0,
            phase_times: PhaseTimes::default(),
            attempts: vec![Attempt {
                outcome: Some(AttemptOutcome::Held),
                estimate: Some(CountEstimate {
                    count: est,
                    votes: [0, 2, 1],
                }),
                ..Attempt::default()
            }],
            placed_true: None,
            link: None,
            bin_check: bin,
        },
    }
}

#[test]
fn technician_counts_and_labels_score_a_real_rig_record() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-labels");
    let _ = std::fs::remove_dir_all(&root);
    let dir = root.join("rec");
    let profile = Profile::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/m6-cobotta.toml"
    ))
    .unwrap()
    .edited(|r| r.campaign.trials = 3)
    .unwrap();
    let manifest = Manifest::new(&profile, Some("m".into()), "cobotta".into());
    let mut w = records::create(&dir, &profile, &manifest).unwrap();
    let counted = |placed| {
        Some(BinCheck {
            placed,
            verified: true,
        })
    };
    w.write(&task(0, 1, counted(1))).unwrap();
    w.write(&task(1, 1, counted(2))).unwrap();
    w.write(&task(2, 1, None)).unwrap();
    let report = |json: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_ffpick"));
        c.arg("report").arg(&dir);
        if json {
            c.arg("--json");
        }
        String::from_utf8_lossy(&common::run_ok(&mut c).stdout).into_owned()
    };
    let j: serde_json::Value = serde_json::from_str(report(true).trim()).unwrap();
    assert_eq!(
        (j["verified"].clone(), j["unverified"].clone()),
        (2.into(), 1.into())
    );
    assert_eq!(j["success_rate"], 0.5, "{j}");
    assert_eq!(j["placed"]["multiple"], 1);
    assert!(j["estimation_accuracy"].is_null(), "no labels yet: {j}");

    // Labels: task 0 held one (estimate right), task 1 two (wrong); task 2 left unlabelled.
    for (t, n) in [(0, 1), (1, 2)] {
        ffpick::app::capture::label_attempt(&dir, t, 1, n).unwrap();
    }
    let j: serde_json::Value = serde_json::from_str(report(true).trim()).unwrap();
    assert_eq!(j["estimation_accuracy"], 0.5, "{j}");
    let text = report(false);
    assert!(
        text.contains("scored by the technician's count: 2 of 3 tasks; 1 unverified"),
        "{text}"
    );
}
