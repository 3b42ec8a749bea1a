//! Datasets that learn from picks, on the pile test rig (`common::pile_rig`): estimation campaigns keep every
//! move-and-stop trace, `add_from_campaign` turns them into labelled picked samples exactly once,
//! `capture_from_picks` captures from blind picks, and training refuses a corrupt sample.

use crate::common;

use crate::common::pile_rig::{FreqEstimator, PileRig, small_campaign};
use ffpick::campaign::{CampaignControl, TaskRecord};
use ffpick::counting::CountEstimator;
use ffpick::dataset::{self, Dataset, Origin, PickedPlan};
use ffpick::profile::Profile;
use ffpick::records::{self, Manifest, Start, traces};
use ffpick::rig::Rig;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("teach-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn campaign(dir: &Path, p: &Profile) -> records::Record {
    let (rec, stopped) = run_campaign(dir, p, &FreqEstimator::new(p), 2);
    assert!(!stopped);
    rec
}

/// A new campaign record at `dir` on the pile rig, `jobs` tasks at a time.
fn run_campaign(
    dir: &Path,
    p: &Profile,
    est: &dyn CountEstimator,
    jobs: usize,
) -> (records::Record, bool) {
    let control = CampaignControl::new();
    let manifest = Manifest::new(p, Some(est.model_hash()), "pile test rig".into());
    let factory = || Ok(Box::new(PileRig::new(p)) as Box<dyn Rig>);
    records::run_campaign(
        dir,
        Start::New {
            profile: p,
            manifest,
        },
        Some(est),
        &factory,
        jobs,
        &control,
        &mut |_: &TaskRecord| {},
        &|_, _| {},
    )
    .unwrap()
}

/// (task, attempt, true count) of every attempt that ran a move-and-stop.
fn measured(rec: &records::Record) -> Vec<(u64, u32, u32)> {
    let mut out = Vec::new();
    for t in &rec.tasks {
        for (i, a) in t.outcome.attempts.iter().enumerate() {
            if a.estimate.is_some() {
                out.push((t.index, i as u32 + 1, a.true_held.unwrap().min(2)));
            }
        }
    }
    out
}

/// A 4-task M6 estimation campaign recorded at `tmp(name)`: its folder, record and what it measured.
fn recorded(name: &str) -> (PathBuf, records::Record, Vec<(u64, u32, u32)>) {
    let p = small_campaign("m6-sim", 4, true);
    let dir = tmp(name);
    let rec = campaign(&dir, &p);
    let want = measured(&rec);
    (dir, rec, want)
}

#[test]
fn campaign_traces_become_picked_samples_once() {
    let (dir, rec, want) = recorded("record");
    assert!(!want.is_empty(), "no attempt reached the move-and-stop");
    for &(task, attempt, _) in &want {
        let tr = traces::read_trace(&dir, task, attempt, false)
            .unwrap()
            .unwrap()
            .trace;
        assert!(
            tr.len() > 100,
            "task {task} attempt {attempt}: {} rows",
            tr.len()
        );
    }
    let files = std::fs::read_dir(dir.join(traces::TRACES_DIR))
        .unwrap()
        .count();
    assert_eq!(files, want.len(), "one trace file per move-and-stop");

    let root = tmp("ds-root");
    let mut ds = Dataset::create_or_open(&root, "picks").unwrap();
    let r = dataset::add_from_campaign(&mut ds, &dir).unwrap();
    assert_eq!((r.added as usize, r.already, r.missing), (want.len(), 0, 0));
    let samples = ds.load_strict().unwrap();
    let got: Vec<u32> = samples.iter().map(|s| s.count).collect();
    let truth: Vec<u32> = want.iter().map(|w| w.2).collect();
    assert_eq!(got, truth);
    assert!(samples.iter().all(|s| s.origin == Origin::Picked));
    let seeds: Vec<u64> = samples.iter().map(|s| s.seed.unwrap()).collect();
    let want_seeds: Vec<u64> = want
        .iter()
        .map(|w| rec.tasks[w.0 as usize].outcome.seed)
        .collect();
    assert_eq!(seeds, want_seeds);

    // Idempotent: a second add (also after reopening) appends nothing.
    let r = dataset::add_from_campaign(&mut ds, &dir).unwrap();
    assert_eq!((r.added, r.already as usize), (0, want.len()));
    let mut again = Dataset::open(&root, "picks").unwrap();
    let r = dataset::add_from_campaign(&mut again, &dir).unwrap();
    assert_eq!(r.added, 0);
    assert_eq!(again.len(), want.len());
}

#[test]
fn a_count_filter_adds_only_those_counts_and_a_later_full_add_the_rest() {
    let (dir, _, want) = recorded("record-counts");
    let pick = want[0].2;
    let matching = want.iter().filter(|w| w.2 == pick).count();
    assert!(
        matching < want.len(),
        "the record needs two counts: {want:?}"
    );

    let root = tmp("ds-counts");
    let mut ds = Dataset::create_or_open(&root, "picks").unwrap();
    let r = dataset::add_counts_from_campaign(&mut ds, &dir, &[pick]).unwrap();
    assert_eq!(
        (r.added as usize, r.other_count as usize, r.already),
        (matching, want.len() - matching, 0)
    );
    assert!(ds.load_strict().unwrap().iter().all(|s| s.count == pick));

    let r = dataset::add_from_campaign(&mut ds, &dir).unwrap();
    assert_eq!(
        (r.added as usize, r.already as usize, r.other_count),
        (want.len() - matching, matching, 0)
    );
}

/// A real rig has no ground truth: strip it from the record's task lines.
fn strip_truth(dir: &Path) {
    let text = std::fs::read_to_string(dir.join(records::TASKS_FILE)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
        for a in v["attempts"].as_array_mut().unwrap() {
            a["true_held"] = serde_json::Value::Null;
        }
        out.push_str(&format!("{v}\n"));
    }
    std::fs::write(dir.join(records::TASKS_FILE), out).unwrap();
}

#[test]
fn real_rig_attempts_are_labelled_by_the_cli_and_listed_until_they_are() {
    use ffpick::app::{AppError, capture};
    let p = small_campaign("m6-sim", 3, true);
    let dir = tmp("record-label");
    let rec = campaign(&dir, &p);
    let want = measured(&rec);
    assert!(want.len() >= 2, "{want:?}");
    strip_truth(&dir);
    let todo = capture::unlabelled_attempts(&dir).unwrap();
    let listed: Vec<(u64, u32)> = todo.iter().map(|m| (m.task, m.attempt)).collect();
    let measured: Vec<(u64, u32)> = want.iter().map(|w| (w.0, w.1)).collect();
    assert_eq!(listed, measured);

    let (task, attempt, _) = want[1];
    common::run_ok(
        std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["dataset", "label", "--from-campaign"])
            .arg(&dir)
            .args(["--task", &task.to_string()])
            .args(["--attempt", &attempt.to_string()])
            .args(["--count", "1"]),
    );
    assert_eq!(
        traces::read_labels(&dir)
            .unwrap()
            .into_iter()
            .collect::<Vec<_>>(),
        vec![((task, attempt), 1)]
    );
    let left: Vec<(u64, u32)> = capture::unlabelled_attempts(&dir)
        .unwrap()
        .iter()
        .map(|m| (m.task, m.attempt))
        .collect();
    assert_eq!(left.len(), measured.len() - 1);
    assert!(!left.contains(&(task, attempt)));

    // Attempts that did not run a move-and-stop, and counts that are not a class, are refused.
    let e = capture::label_attempt(&dir, 99, 1, 1).unwrap_err();
    assert!(
        matches!(
            e,
            AppError::NoSuchAttempt {
                task: 99,
                attempt: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let e = capture::label_attempt(&dir, task, attempt, 3).unwrap_err();
    assert!(
        matches!(e, AppError::Capture(dataset::CaptureError::BadCount(3))),
        "{e:?}"
    );

    let root = tmp("ds-label");
    let mut ds = Dataset::create_or_open(&root, "real").unwrap();
    let r = dataset::add_from_campaign(&mut ds, &dir).unwrap();
    assert_eq!(
        (r.added as usize, r.unlabelled as usize),
        (1, want.len() - 1)
    );
    assert_eq!(ds.entries()[0].labels.count, 1);
}

#[test]
fn real_rig_records_add_only_technician_labelled_attempts() {
    let p = small_campaign("m6-sim", 3, true);
    let dir = tmp("record-real");
    let rec = campaign(&dir, &p);
    let want = measured(&rec);
    assert!(!want.is_empty());
    strip_truth(&dir);
    let (task, attempt, _) = want[0];
    traces::append_label(
        &dir,
        traces::TechnicianLabel {
            task,
            attempt,
            count: 2,
        },
    )
    .unwrap();
    let root = tmp("ds-real");
    let mut ds = Dataset::create_or_open(&root, "real").unwrap();
    let r = dataset::add_from_campaign(&mut ds, &dir).unwrap();
    assert_eq!(
        (r.added as usize, r.unlabelled as usize),
        (1, want.len() - 1)
    );
    assert_eq!(ds.entries()[0].labels.count, 2);
    assert_eq!(ds.entries()[0].labels.held, None);
}

#[test]
fn pick_capture_labels_from_ground_truth_and_drops_back() {
    let p = small_campaign("m6-sim", 1, false);
    let root = tmp("ds-pick");
    let mut ds = Dataset::create_or_open(&root, "pick").unwrap();
    let mut rig = PileRig::new(&p);
    let stop = AtomicBool::new(false);
    let mut seen = Vec::new();
    let r = dataset::capture_from_picks(&mut rig, &p, &mut ds, 3, None, &stop, &mut |m| {
        seen.push(m.labels.held)
    })
    .unwrap();
    assert_eq!(r.added, 3);
    assert_eq!(ds.len(), 3);
    for (m, held) in ds.entries().iter().zip(&seen) {
        assert_eq!(m.labels.origin, Some(Origin::Picked));
        assert_eq!(Some(m.labels.count), held.map(|h| h.min(2)));
        assert!(m.labels.seed.is_some() && m.labels.outcome.is_some());
    }
    let plan = PickedPlan::of(ds.entries());
    assert_eq!(plan.picked.iter().sum::<u32>(), 3);
    // A second capture continues with new seeds instead of repeating the first picks.
    let first_seeds: Vec<u64> = ds.entries().iter().filter_map(|m| m.labels.seed).collect();
    dataset::capture_from_picks(&mut rig, &p, &mut ds, 1, None, &stop, &mut |_| {}).unwrap();
    let new_seed = ds.entries()[3].labels.seed.unwrap();
    assert!(!first_seeds.contains(&new_seed));
}

#[test]
fn a_corrupt_sample_is_refused_by_name_and_nothing_is_touched() {
    let p = small_campaign("m6-sim", 2, true);
    let dir = tmp("record-corrupt");
    campaign(&dir, &p);
    for (case, edit) in [("truncated", 0usize), ("nan", 1), ("label", 2)] {
        let root = tmp(&format!("ds-corrupt-{case}"));
        let mut ds = Dataset::create_or_open(&root, "c").unwrap();
        dataset::add_from_campaign(&mut ds, &dir).unwrap();
        assert!(ds.len() >= 2, "{case}");
        let victim = root.join("c").join(&ds.entries()[1].file);
        let text = std::fs::read_to_string(&victim).unwrap();
        let bad = match edit {
            0 => text[..text.len() - 7].to_string(),
            1 => {
                let body = text.trim_end_matches('\n');
                let (head, last) = body.rsplit_once('\n').unwrap();
                let (row, _) = last.rsplit_once(',').unwrap();
                format!("{head}\n{row},NaN\n")
            }
            _ => text.replacen("# count: ", "# count: 7", 1),
        };
        std::fs::write(&victim, &bad).unwrap();
        let listing = |d: &Path| {
            let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| {
                    let e = e.unwrap();
                    (
                        e.file_name().to_string_lossy().into_owned(),
                        std::fs::read(e.path()).unwrap(),
                    )
                })
                .collect();
            v.sort();
            v
        };
        let before = listing(&root.join("c"));
        let err = Dataset::open(&root, "c")
            .unwrap()
            .load_strict()
            .unwrap_err()
            .to_string();
        assert!(err.contains(&ds.entries()[1].file), "{case}: {err}");
        assert_eq!(listing(&root.join("c")), before, "{case}");
    }
}

#[test]
fn training_reports_held_out_picked_accuracy() {
    use ffpick::estimate::{LabelledTrace, synthetic, train};
    let p = common::profile("m6-sim");
    let sample = |count: u32, seed: u64, origin: Origin| LabelledTrace {
        trace: synthetic::trace(&p, count, None, seed),
        count,
        pose: None,
        origin,
        seed: Some(seed),
        file: format!("s{seed}"),
    };
    let mut set: Vec<LabelledTrace> = (0..30u64)
        .map(|i| sample((i % 3) as u32, i, Origin::Staged))
        .collect();
    let (_, staged_only) = train(&set, &p, false).unwrap();
    assert_eq!(staged_only.picked_accuracy, None);
    let json = serde_json::to_value(&staged_only).unwrap();
    assert!(json["picked_accuracy"].is_null() && json["picked_confusion"].is_null());

    set.extend((100..140u64).map(|i| sample((i % 3) as u32, i, Origin::Picked)));
    let (_, r) = train(&set, &p, false).unwrap();
    // The staged split is unchanged by the picked samples beside it.
    assert_eq!(
        (r.n_test, r.confusion),
        (staged_only.n_test, staged_only.confusion)
    );
    assert_eq!(r.n_picked_train + r.n_picked_test, 40);
    assert!(r.n_picked_test >= 3 && r.n_picked_train >= 20, "{r:?}");
    let m = r.picked_confusion.unwrap();
    assert_eq!(m.iter().flatten().sum::<u32>() as usize, r.n_picked_test);
    let diag: u32 = (0..3).map(|k| m[k][k]).sum();
    assert_eq!(
        r.picked_accuracy,
        Some(diag as f64 / r.n_picked_test as f64)
    );
    assert!(r.picked_accuracy.unwrap() > 0.8, "{r:?}");
}

/// The frequency estimator, but every decision within 0.1 of the boundary: always unsure.
struct Unsure(FreqEstimator);

impl CountEstimator for Unsure {
    fn estimate(
        &self,
        trace: &ffpick::trace::Trace,
    ) -> Result<ffpick::counting::CountEstimate, ffpick::counting::CountError> {
        self.0.estimate(trace)
    }
    fn model_hash(&self) -> String {
        "unsure".into()
    }
    fn decide(
        &self,
        trace: &ffpick::trace::Trace,
    ) -> Result<ffpick::counting::Decided, ffpick::counting::CountError> {
        let e = self.0.estimate(trace)?;
        // Signs that elect e.count, magnitudes under the margin.
        let d = [[0u32, 1], [0, 2], [1, 2]]
            .iter()
            .map(|&pair| {
                let f = if pair[0] == e.count { 0.1 } else { -0.1 };
                (pair, f)
            })
            .collect();
        Ok(ffpick::counting::Decided {
            estimate: e,
            decisions: Some(d),
            evidence: None,
        })
    }
}

#[test]
fn unsure_estimates_are_measured_twice_and_both_are_kept() {
    let p = small_campaign("m6-sim", 3, true)
        .edited(|r| r.estimator.remeasure = true)
        .unwrap();
    assert_eq!(p.estimator().remeasure_margin(), Some(0.25));
    let dir = tmp("record-remeasure");
    let est = Unsure(FreqEstimator::new(&p));
    let (rec, _) = run_campaign(&dir, &p, &est, 1);
    let measured: Vec<_> = rec
        .tasks
        .iter()
        .flat_map(|t| t.outcome.attempts.iter().map(move |a| (t.index, a)))
        .enumerate()
        .filter(|(_, (_, a))| a.estimate.is_some())
        .collect();
    assert!(!measured.is_empty());
    let mut time = 0.0;
    for (_, (_, a)) in &measured {
        let r = a.remeasure.expect("every unsure estimate is remeasured");
        assert!(r.time_s > 0.5, "{r:?}");
        time += r.time_s;
    }
    let s = rec.summary();
    assert_eq!(s.remeasures as usize, measured.len());
    assert!((s.remeasure_time_s - time).abs() < 1e-9);
    let files = std::fs::read_dir(dir.join(traces::TRACES_DIR))
        .unwrap()
        .count();
    assert_eq!(files, 2 * measured.len());
    let root = tmp("ds-remeasure");
    let mut ds = Dataset::create_or_open(&root, "r").unwrap();
    let added = dataset::add_from_campaign(&mut ds, &dir).unwrap().added;
    assert_eq!(added as usize, 2 * measured.len());
    // Off by default: the shipped profile never remeasures.
    assert_eq!(
        small_campaign("m6-sim", 1, true)
            .estimator()
            .remeasure_margin(),
        None
    );
}
