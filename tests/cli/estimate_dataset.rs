//! Datasets: append-only sample files + manifest, loading after an interrupted capture, the
//! paper's guided plan, and `capture_one` driving a rig through the move-and-stop.

use crate::common;

use crate::common::fake_rig::FakeRig;
use ffpick::dataset::{CaptureError, Dataset, Labels, MANIFEST, capture_one};
use ffpick::estimate::synthetic;
use ffpick::pose::Pose;
use ffpick::rig::{Arm, GraspPose};
use ffpick::sensor::FingerReading;
use std::path::PathBuf;

fn fresh_root(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    root
}

#[test]
fn samples_are_readable_files_and_load_back() {
    let p = common::profile("m6-sim");
    let root = fresh_root("ds-roundtrip");
    let mut ds = Dataset::create_or_open(&root, "m6").unwrap();
    let tr = synthetic::trace(&p, 1, Some(GraspPose::ShaftHorizontal), 7);
    let mut labels = Labels::new(&p, 1, Some(GraspPose::ShaftHorizontal), "test rig");
    labels.seed = Some(7);
    labels.timestamp = "2026-12-12T17:00:00Z".into();
    let meta = ds.append(&tr, &labels).unwrap();
    assert_eq!(meta.file, "0001-c1-p3.csv");
    let text = std::fs::read_to_string(root.join("m6").join(&meta.file)).unwrap();
    assert!(text.starts_with("# ffpick dataset sample\n# count: 1\n# pose: 3 (shaft grasped"));
    assert!(text.contains("# object: M6") && text.contains("t_s,t11,t12,t21,t22,d1,d2\n"));

    let again = Dataset::open(&root, "m6").unwrap();
    let (samples, report) = again.load().unwrap();
    assert!(report.skipped.is_empty(), "{report:?}");
    assert_eq!(samples.len(), 1);
    assert_eq!(samples[0].trace.rows, tr.rows);
    assert_eq!(
        (samples[0].count, samples[0].pose),
        (1, Some(GraspPose::ShaftHorizontal))
    );
    assert_eq!(again.entries()[0].labels, labels);

    let e = Dataset::open(&root, "nope").unwrap_err();
    assert!(
        matches!(&e, ffpick::dataset::DatasetError::NotFound { name, .. } if name == "nope"),
        "{e}"
    );
    assert!(
        e.to_string().contains("ffpick capture --dataset nope"),
        "{e}"
    );
    assert!(matches!(
        ds.append(&tr, &Labels::new(&p, 3, None, "x")),
        Err(ffpick::dataset::DatasetError::BadCount(3))
    ));
}

#[test]
fn a_dataset_interrupted_mid_capture_still_loads_and_grows() {
    let p = common::profile("m6-sim");
    let root = fresh_root("ds-interrupted");
    let mut ds = Dataset::create_or_open(&root, "cut").unwrap();
    for i in 0..4u32 {
        let pose = (i % 3 == 1).then_some(GraspPose::HeadHorizontal);
        let tr = synthetic::trace(&p, i % 3, pose, i as u64);
        ds.append(&tr, &Labels::new(&p, i % 3, pose, "test rig"))
            .unwrap();
    }
    let dir = root.join("cut");
    // A crash at each stage of the next append: a temporary file half written, a renamed
    // sample file whose manifest line never came, and a manifest line cut mid-way.
    std::fs::write(
        dir.join(".0006-c1.csv.tmp"),
        "# ffpick dataset sample\n# cou",
    )
    .unwrap();
    std::fs::copy(dir.join("0001-c0.csv"), dir.join("0005-c2.csv")).unwrap();
    let mut manifest = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
    manifest.push_str("{\"file\":\"0005-c2.csv\",\"count\":2,\"po");
    std::fs::write(dir.join(MANIFEST), &manifest).unwrap();

    let mut ds = Dataset::open(&root, "cut").unwrap();
    let (samples, report) = ds.load().unwrap();
    assert_eq!(samples.len(), 4);
    assert_eq!(report.skipped.len(), 1, "{report:?}");
    assert!(report.skipped[0].contains("interrupted"), "{report:?}");
    assert_eq!(ds.plan().done(), 4);

    // Capturing resumes: the torn line is trimmed and no file on disk is overwritten.
    let tr = synthetic::trace(&p, 2, None, 9);
    let meta = ds
        .append(&tr, &Labels::new(&p, 2, None, "test rig"))
        .unwrap();
    assert_eq!(meta.file, "0007-c2.csv");
    let ds = Dataset::open(&root, "cut").unwrap();
    let (samples, report) = ds.load().unwrap();
    assert_eq!(samples.len(), 5);
    assert!(report.skipped.is_empty(), "{report:?}");
    let text = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
    assert_eq!(text.lines().count(), 5);
    assert!(text.ends_with('\n') && !text.contains("\"po\n"));

    // A sample file lost by hand costs that sample only.
    std::fs::remove_file(dir.join("0002-c1-p1.csv")).unwrap();
    let (samples, report) = Dataset::open(&root, "cut").unwrap().load().unwrap();
    assert_eq!(samples.len(), 4);
    assert!(report.skipped[0].contains("0002-c1-p1.csv"), "{report:?}");
}

/// A fake rig whose fingertips ring on t2 after the hand stops, harder with more staged bolts.
fn ringing_rig(can_stage: bool) -> FakeRig {
    let mut rig = FakeRig::new("ringing test rig", Pose::default(), |m| FingerReading {
        t1: 0.0,
        t2: m.since_stop.map_or(0.0, |d| {
            (1.0 + m.staged as f64) * (-d / 0.1).exp() * (std::f64::consts::TAU * 12.0 * d).sin()
        }),
        d: 0.3,
    });
    rig.can_stage = can_stage;
    rig
}

#[test]
fn capture_one_stages_then_runs_the_profiles_move_and_stop() {
    let p = common::profile("m6-sim");
    let mut rig = ringing_rig(true);
    let tr = capture_one(&mut rig, &p, 1, Some(GraspPose::HeadVertical)).unwrap();
    assert_eq!(rig.staged, Some((1, GraspPose::HeadVertical)));
    // The window of the profile (1.6 s at 200 Hz), the hand 100 mm further along x.
    assert_eq!(tr.len(), 320);
    assert!((rig.pose().x - 100.0).abs() < 1e-6, "{:?}", rig.pose());
    // It rang after the stop, on t2 only.
    let t21 = tr.channel_by_name("t21").unwrap();
    assert!(t21.iter().any(|v| v.abs() > 0.5));
    assert!(tr.channel_by_name("t11").unwrap().iter().all(|v| *v == 0.0));

    assert!(matches!(
        capture_one(&mut rig, &p, 3, None),
        Err(CaptureError::BadCount(3))
    ));
    // A rig that knows it dropped the bolts does not hand over a mislabelled sample.
    rig.drops = Some(false);
    capture_one(&mut rig, &p, 2, None).unwrap();
    rig.drops = Some(true);
    let e = capture_one(&mut rig, &p, 2, None).unwrap_err();
    assert_eq!(e, CaptureError::NotHeld { staged: 2, held: 0 });
    capture_one(&mut rig, &p, 0, None).unwrap();

    let mut manual = ringing_rig(false);
    let e = capture_one(&mut manual, &p, 0, None).unwrap_err();
    assert_eq!(e, CaptureError::NeedsTechnician);
    assert!(e.to_string().contains("by hand"));
}
