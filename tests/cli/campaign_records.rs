//! Campaign records on the pile test rig (`common::pile_rig`): reproducible for a seed, the same
//! for any number of workers, resumable after a kill, and replay catches a tampered record.

use crate::common::pile_rig::{FreqEstimator, PileRig, small_campaign};
use ffpick::campaign::{CampaignControl, CampaignError, RigFactoryError, TaskRecord};
use ffpick::counting::CountEstimator;
use ffpick::profile::Profile;
use ffpick::records::{self, Manifest, RecordError, Start};
use ffpick::rig::Rig;
use ffpick::rigs::OpenRigError;
use ffpick::sim::SimError;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("campaign-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn factory(p: &Profile) -> impl Fn() -> Result<Box<dyn Rig>, RigFactoryError> + Sync + '_ {
    move || Ok(Box::new(PileRig::new(p)) as Box<dyn Rig>)
}

/// Run (or resume) a recorded campaign; `stop_at` stops it as task `stop_at` begins, so with one
/// worker exactly the tasks before it are written (the one in flight ends stopped and is dropped).
fn campaign(
    dir: &Path,
    p: &Profile,
    jobs: usize,
    resume: bool,
    stop_at: Option<u64>,
) -> records::Record {
    let est = FreqEstimator::new(p);
    let est: Option<&dyn CountEstimator> = p.campaign().estimation.then_some(&est as _);
    let control = CampaignControl::new();
    let start = if resume {
        Start::Resume
    } else {
        Start::New {
            profile: p,
            manifest: Manifest::new(p, est.map(|e| e.model_hash()), "pile test rig".into()),
        }
    };
    let (rec, _stopped) = records::run_campaign(
        dir,
        start,
        est,
        &factory(p),
        jobs,
        &control,
        &mut |_: &TaskRecord| {},
        &|index, _| {
            if stop_at.is_some_and(|n| index >= n) {
                control.stop();
            }
        },
    )
    .unwrap();
    rec
}

fn tasks_text(dir: &Path) -> String {
    std::fs::read_to_string(dir.join(records::TASKS_FILE)).unwrap()
}

fn summary_without_time(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(records::SUMMARY_FILE)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("finished_unix_s");
    v
}

#[test]
fn same_seed_twice_gives_identical_records() {
    let p = small_campaign("m6-sim", 6, true);
    let (a, b) = (tmp("same-a"), tmp("same-b"));
    let ra = campaign(&a, &p, 1, false, None);
    campaign(&b, &p, 1, false, None);
    assert_eq!(ra.tasks.len(), 6);
    assert_eq!(tasks_text(&a), tasks_text(&b));
    assert_eq!(summary_without_time(&a), summary_without_time(&b));
    assert_eq!(
        std::fs::read_to_string(a.join(records::PROFILE_FILE)).unwrap(),
        std::fs::read_to_string(b.join(records::PROFILE_FILE)).unwrap()
    );
    // The stored profile is the resolved one: it loads and carries the campaign settings.
    assert_eq!(ra.profile.campaign().trials, 6);
    assert_eq!(
        ra.manifest.model_hash.as_deref(),
        Some("freq-test-estimator")
    );
    // Not a constant: tasks differ among themselves, and another seed gives another record.
    assert!(
        ra.tasks
            .windows(2)
            .any(|w| w[0].outcome.time_s != w[1].outcome.time_s)
    );
    let other = p.edited(|r| r.campaign.seed = 2).unwrap();
    let c = tmp("same-c");
    campaign(&c, &other, 1, false, None);
    assert_ne!(tasks_text(&a), tasks_text(&c));
}

#[test]
fn one_and_two_workers_agree() {
    let p = small_campaign("m6-sim", 7, true);
    let (a, b) = (tmp("jobs-1"), tmp("jobs-2"));
    campaign(&a, &p, 1, false, None);
    campaign(&b, &p, 2, false, None);
    assert_eq!(tasks_text(&a), tasks_text(&b));
    assert_eq!(summary_without_time(&a), summary_without_time(&b));
}

#[test]
fn a_killed_campaign_resumes_to_the_same_result() {
    let p = small_campaign("m6-sim", 6, false);
    let full = tmp("resume-full");
    campaign(&full, &p, 1, false, None);

    let cut = tmp("resume-cut");
    let partial = campaign(&cut, &p, 1, false, Some(2));
    assert_eq!(partial.tasks.len(), 2);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join(records::SUMMARY_FILE)).unwrap())
            .unwrap();
    assert_eq!(summary["complete"], false);
    // A crash in the middle of writing the next line leaves it torn.
    let torn = &tasks_text(&full)[tasks_text(&cut).len()..][..40];
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(cut.join(records::TASKS_FILE))
        .unwrap();
    std::io::Write::write_all(&mut f, torn.as_bytes()).unwrap();
    drop(f);
    assert_eq!(
        records::open(&cut).unwrap().tasks.len(),
        partial.tasks.len()
    );

    let resumed = campaign(&cut, &p, 1, true, None);
    assert_eq!(resumed.tasks.len(), 6);
    assert_eq!(tasks_text(&full), tasks_text(&cut));
    assert_eq!(summary_without_time(&full), summary_without_time(&cut));
}

#[test]
fn replay_passes_a_clean_record_and_names_the_first_tampered_task() {
    let p = small_campaign("m6-sim", 5, true);
    let dir = tmp("replay");
    let rec = campaign(&dir, &p, 2, false, None);
    let est = FreqEstimator::new(&p);
    let control = CampaignControl::new();
    let v = records::replay(&rec, Some(&est), &factory(&p), 2, &control).unwrap();
    assert_eq!((v.matched, v.mismatch), (5, None));

    // Tamper with task 3's time, by text, leaving every other byte alone.
    let text = tasks_text(&dir);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let key = "\"time_s\":";
    let at = lines[3].find(key).unwrap() + key.len();
    let len = lines[3][at..].find(',').unwrap();
    lines[3].replace_range(at..at + len, "12.5");
    std::fs::write(dir.join(records::TASKS_FILE), lines.join("\n") + "\n").unwrap();

    let rec = records::open(&dir).unwrap();
    let control = CampaignControl::new();
    let v = records::replay(&rec, Some(&est), &factory(&p), 1, &control).unwrap();
    let m = v.mismatch.expect("tampering is caught");
    assert_eq!((m.index, m.field.as_str()), (3, "time_s"), "{m}");
    assert_eq!(v.matched, 3);

    // A replay with another model is refused rather than reported as a mismatch — even one that
    // counts exactly like the record's, so only the model-hash check can refuse it.
    struct Other(FreqEstimator);
    impl CountEstimator for Other {
        fn estimate(
            &self,
            t: &ffpick::trace::Trace,
        ) -> Result<ffpick::counting::CountEstimate, ffpick::counting::CountError> {
            self.0.estimate(t)
        }
        fn model_hash(&self) -> String {
            "other".into()
        }
    }
    let other = Other(FreqEstimator::new(&p));
    match records::replay(&rec, Some(&other), &factory(&p), 1, &CampaignControl::new()) {
        Err(RecordError::Invalid(msg)) => assert_eq!(
            msg,
            "the record was made with model freq-test-estimator but the model given is other"
        ),
        other => panic!("a replay with another model was not refused: {other:?}"),
    }
}

#[test]
fn resume_keeps_a_whole_unterminated_line_and_drops_only_a_torn_one() {
    let p = small_campaign("m6-sim", 4, false);
    let dir = tmp("resume-edges");
    let stopped = campaign(&dir, &p, 1, false, Some(2));
    let n = stopped.tasks.len();
    assert_eq!(n, 2);
    let path = dir.join(records::TASKS_FILE);
    let full = std::fs::read(&path).unwrap();

    // A crash between the last task's JSON and its newline: the task is whole, keep it.
    std::fs::write(&path, &full[..full.len() - 1]).unwrap();
    let rec = records::open(&dir).unwrap();
    assert_eq!(rec.tasks.len(), n);
    assert_eq!(rec.lines, stopped.lines);

    // A tail torn inside a multi-byte character: the record still opens, the torn line goes.
    let mut torn = full.clone();
    torn.extend_from_slice(b"{\"index\":99,\"note\":\"\xE2\x82");
    std::fs::write(&path, &torn).unwrap();
    assert_eq!(records::open(&dir).unwrap().tasks.len(), n);

    // Resuming from the unterminated state reruns nothing already done, and ends complete.
    std::fs::write(&path, &full[..full.len() - 1]).unwrap();
    let resumed = campaign(&dir, &p, 1, true, None);
    assert_eq!(resumed.tasks.len(), 4);
    assert_eq!(&resumed.lines[..n], &stopped.lines[..]);

    // More task lines than trials: not this campaign's record.
    let mut text = std::fs::read_to_string(&path).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let mut extra = last.clone();
    extra["index"] = serde_json::Value::from(4);
    text += &format!("{extra}\n");
    std::fs::write(&path, text).unwrap();
    let e = match records::open(&dir) {
        Ok(_) => panic!("accepted 5 tasks of 4"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("5 task lines, but the campaign has 4 trials"),
        "{e}"
    );
}

#[test]
fn a_rig_that_cannot_be_opened_ends_the_campaign_with_its_typed_error() {
    let p = small_campaign("m6-sim", 2, false);
    let dir = tmp("no-rig");
    let no_rig = || -> Result<Box<dyn Rig>, RigFactoryError> {
        Err(OpenRigError::Sim {
            file: "x.toml".into(),
            source: SimError::NoSimSection("x.toml".into()),
        }
        .into())
    };
    let r = records::run_campaign(
        &dir,
        Start::New {
            profile: &p,
            manifest: Manifest::new(&p, None, "no rig".into()),
        },
        None,
        &no_rig,
        1,
        &CampaignControl::new(),
        &mut |_: &TaskRecord| {},
        &|_, _| {},
    );
    match r {
        Err(RecordError::Campaign(CampaignError::Rig(e))) => match e.downcast_ref() {
            Some(OpenRigError::Sim { file, source }) => {
                assert_eq!(file, "x.toml");
                assert_eq!(source.to_string(), "profile x.toml has no [rig.sim] table");
            }
            _ => panic!("not the factory's error: {e:?}"),
        },
        other => panic!("not a rig error: {other:?}"),
    }
    // The record was created and holds no task.
    assert_eq!(records::open(&dir).unwrap().tasks.len(), 0);
}

#[test]
fn a_sink_that_fails_stops_the_campaign_with_the_sinks_own_error() {
    let p = small_campaign("m6-sim", 3, false);
    let mut sink = ffpick::campaign::FnSink(|_: &TaskRecord| -> Result<(), _> {
        Err(RecordError::Invalid("disk full".into()).into())
    });
    let r = ffpick::campaign::run(
        &p,
        None,
        &factory(&p),
        ffpick::campaign::Options::default(),
        &CampaignControl::new(),
        &mut sink,
        &|_, _| {},
    );
    match r {
        Err(CampaignError::Sink(e)) => assert!(
            matches!(e.downcast_ref::<RecordError>(), Some(RecordError::Invalid(m)) if m == "disk full"),
            "{e:?}"
        ),
        other => panic!("not the sink's error: {other:?}"),
    }
}
