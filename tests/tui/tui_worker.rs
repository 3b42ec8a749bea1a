//! The workers and the event loop with test doubles for the rig and the library services:
//! capture, retrain, a 3-task campaign and a safe quit, all through the one event channel.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::app::AppError;
use ffpick::counting::{CountEstimate, CountEstimator};
use ffpick::pipeline::AttemptOutcome;
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{GraspPose, Rig, SensorStream};
use ffpick::sensor::FingerReading;
use ffpick::trace::Trace;
use ffpick::tui::event::AppEvent;
use ffpick::tui::rig_handle::{SharedRig, TappedRig};
use ffpick::tui::services::{CampaignCtx, Services};
use ffpick::tui::shared::ModelSlot;
use ffpick::tui::state::CampaignPhase;
use ffpick::tui::view::{CapturedView, DatasetView, TrainView, plan_rows};
use ffpick::tui::worker::{Shared, spawn_rig_worker, spawn_trainer};
use ffpick::tui::{App, Command, handle_event, run_loop};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::tui_common;

use crate::common::fake_rig::FakeRig;

/// A fake rig at `pose` whose fingers read a fixed ring; `shutdown` sets `shut`.
fn fake_rig(pose: Pose, shut: Arc<AtomicBool>) -> Box<dyn Rig> {
    let mut rig = FakeRig::new("fake rig", pose, |m| FingerReading {
        t1: 0.5,
        t2: ((m.t * 50.0).sin() * 10.0).round() / 10.0,
        d: 0.4,
    });
    rig.jaw_width = 10.0;
    rig.shut = shut;
    Box::new(rig)
}

struct Always1;
impl CountEstimator for Always1 {
    fn estimate(&self, _: &Trace) -> Result<CountEstimate, ffpick::counting::CountError> {
        Ok(CountEstimate {
            count: 1,
            votes: [0, 2, 1],
        })
    }
    fn model_hash(&self) -> String {
        "always1".into()
    }
}

#[derive(Default)]
struct Fake {
    samples: Mutex<Vec<(u32, Option<GraspPose>)>>,
    /// The technician's answers a picked capture got.
    answers: Mutex<Vec<Option<u32>>>,
    shut: Arc<AtomicBool>,
    tasks_run: AtomicU32,
    /// Opens of the rig to refuse before one succeeds.
    refuse_opens: AtomicU32,
}

impl Fake {
    fn view(&self) -> DatasetView {
        let s = self.samples.lock().unwrap();
        let mut rows = plan_rows(&ffpick::dataset::Plan::paper());
        for (c, p) in s.iter() {
            if let Some(r) = rows
                .iter_mut()
                .find(|r| r.count == *c && (r.pose.is_none() || r.pose == *p))
            {
                r.have += 1;
            }
        }
        DatasetView {
            name: "fake".into(),
            rows,
            total: s.len() as u32,
            picked: None,
        }
    }
}

impl Services for Fake {
    fn open_rig(&self, _: &Profile) -> Result<Box<dyn Rig>, AppError> {
        if self.refuse_opens.load(Ordering::SeqCst) > 0 {
            self.refuse_opens.fetch_sub(1, Ordering::SeqCst);
            return Err(AppError::File(ffpick::fsio::FileError::new(
                "/dev/ttyUSB0",
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or directory"),
            )));
        }
        Ok(fake_rig(Pose::at(250.0, -60.0, 45.0), self.shut.clone()))
    }
    fn dataset(&self, _: &Profile) -> Result<DatasetView, AppError> {
        Ok(self.view())
    }
    fn capture(
        &self,
        rig: &mut dyn Rig,
        profile: &Profile,
        count: u32,
        pose: Option<GraspPose>,
    ) -> Result<(CapturedView, DatasetView), AppError> {
        let mut trace = Trace::new(profile.period_s());
        for _ in 0..320 {
            trace.push(&rig.next_sample()?);
        }
        self.samples.lock().unwrap().push((count, pose));
        Ok((
            CapturedView {
                label: format!("{count} bolts"),
                id: "s1".into(),
                trace,
            },
            self.view(),
        ))
    }
    /// Two picks on a rig without ground truth: each asks for the count.
    fn capture_picks(
        &self,
        rig: &mut dyn Rig,
        _: &Profile,
        _: u32,
        _: &ffpick::tui::shared::RunControl,
        ask: &mut ffpick::dataset::PickLabeller<'_>,
        _: &mut ffpick::tui::services::Progress<'_>,
    ) -> Result<(String, DatasetView), AppError> {
        for _ in 0..2 {
            rig.next_sample()?;
            let answer = ask();
            self.answers.lock().unwrap().push(answer);
        }
        Ok(("2 picks".into(), self.view()))
    }
    fn discard_last(&self, _: &Profile) -> Result<(String, DatasetView), AppError> {
        self.samples.lock().unwrap().pop();
        Ok(("s1".into(), self.view()))
    }
    fn load_model(&self, _: &Profile) -> Result<Option<Arc<dyn CountEstimator>>, AppError> {
        Ok(None)
    }
    fn train(&self, _: &Profile) -> Result<(TrainView, Arc<dyn CountEstimator>), AppError> {
        Ok((
            TrainView {
                samples: 1,
                test_accuracy: 1.0,
                cv_accuracy: 1.0,
                confusion: [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                c: 1.0,
                gamma: 1.0,
                model_path: "m".into(),
                model_hash: "always1".into(),
                picked_accuracy: None,
                dataset: "d".into(),
                trained_at: "-".into(),
            },
            Arc::new(Always1),
        ))
    }
    fn campaign(&self, mut rig: SharedRig, ctx: &CampaignCtx) -> Result<(), AppError> {
        let model = ctx.model.get().ok_or(AppError::NoModel)?;
        let dir = std::path::PathBuf::from("fake-record");
        let _ = ctx.events.send(AppEvent::CampaignStarted {
            dir: dir.clone(),
            trials: ctx.trials,
            estimation: ctx.estimation,
        });
        let mut stopped = false;
        for i in 0..ctx.trials {
            if ctx.control.is_stopped() {
                stopped = true;
                break;
            }
            for _ in 0..50 {
                rig.next_sample()?;
            }
            let est = model.estimate(&Trace::default()).unwrap().count;
            self.tasks_run.fetch_add(1, Ordering::SeqCst);
            let xy = [240.0 + i as f64, -60.0];
            let _ = ctx.events.send(AppEvent::AttemptEnded {
                start_xy: xy,
                outcome: AttemptOutcome::Held,
            });
            let a = tui_common::attempt(xy, AttemptOutcome::Held, Some((est, 1)));
            let mut outcome = tui_common::task(10.0, 1, vec![a]);
            // A real rig: no truth; the technician is asked, as the library's runner asks.
            if let Some(ask) = &ctx.ask_bin {
                outcome.placed_true = None;
                outcome.bin_check =
                    ask(u64::from(i), outcome.pipeline_placed()).check(outcome.pipeline_placed());
            }
            let _ = ctx.events.send(AppEvent::CampaignTask {
                index: i,
                outcome: Box::new(outcome),
                wall_s: i as f64,
            });
        }
        let _ = ctx.events.send(AppEvent::CampaignFinished { dir, stopped });
        Ok(())
    }
}

struct Harness {
    app: App,
    rx: Receiver<AppEvent>,
    cmd: Sender<Command>,
    train: Sender<()>,
    fake: Arc<Fake>,
}

impl Harness {
    fn new() -> Harness {
        Harness::on("profiles/m6-sim.toml")
    }

    fn on(profile: &str) -> Harness {
        Harness::with(profile, Fake::default())
    }

    fn with(profile: &str, fake: Fake) -> Harness {
        let (tx, rx) = mpsc::channel();
        let app = App::new(Profile::load(profile).unwrap());
        let fake = Arc::new(fake);
        let sh = Shared {
            services: fake.clone(),
            profile: app.live_profile.clone(),
            model: ModelSlot::default(),
            control: app.control.clone(),
            events: tx,
        };
        let (cmd, cmd_rx) = mpsc::channel();
        let (train, train_rx) = mpsc::channel();
        spawn_rig_worker(sh.clone(), cmd_rx).unwrap();
        spawn_trainer(sh, train_rx).unwrap();
        Harness {
            app,
            rx,
            cmd,
            train,
            fake,
        }
    }

    fn dispatch(&mut self) {
        for c in self.app.outbox.drain(..) {
            match c {
                Command::Train => self.train.send(()).unwrap(),
                c => self.cmd.send(c).unwrap(),
            }
        }
    }

    fn key(&mut self, c: char) {
        let code = match c {
            '\n' => KeyCode::Enter,
            '\x1b' => KeyCode::Esc,
            c => KeyCode::Char(c),
        };
        handle_event(
            &mut self.app,
            AppEvent::Key(KeyEvent::new(code, KeyModifiers::NONE)),
        );
        self.dispatch();
    }

    /// Handle events until `done` holds (a generous bound; the doubles answer in milliseconds).
    fn until(&mut self, what: &str, done: impl Fn(&App) -> bool) {
        for _ in 0..10_000 {
            if done(&self.app) {
                return;
            }
            match self.rx.recv_timeout(Duration::from_secs(10)) {
                Ok(ev) => {
                    handle_event(&mut self.app, ev);
                    self.dispatch();
                }
                Err(e) => panic!("waiting for {what}: {e}"),
            }
        }
        panic!("waiting for {what}: too many events");
    }
}

#[test]
fn capture_train_campaign_quit() {
    let mut h = Harness::new();
    h.until("the rig", |a| {
        a.rig.is_some() && a.capture.dataset.is_some()
    });
    assert_eq!(h.app.rig.as_deref(), Some("fake rig"));
    h.until("idle samples", |a| a.live.last.is_some());

    h.key('3');
    h.key(' ');
    assert!(h.app.capture.busy);
    h.until("the capture", |a| !a.capture.busy);
    assert_eq!(h.app.capture.dataset.as_ref().unwrap().total, 1);
    assert_eq!(h.app.capture.last.as_ref().unwrap().trace.len(), 320);
    assert_eq!(h.app.capture.spectra.len(), 6);
    assert!(
        h.app.live.received >= 320,
        "capture samples reach the Live pane"
    );
    h.key('x');
    h.key('y');
    h.until("the discard", |a| !a.capture.busy);
    assert_eq!(h.app.capture.dataset.as_ref().unwrap().total, 0);

    // Estimation without a model: the campaign refuses, with the reason in the status bar.
    h.key('5');
    h.key('s');
    h.until("the refusal", |a| !a.campaign.active());
    assert!(
        matches!(&h.app.status, Some(ffpick::tui::app::Status::Error(e)) if e.contains("estimation needs a model"))
    );

    h.key('4');
    h.key('t');
    h.key('y');
    h.until("training", |a| !a.train.busy);
    assert!(h.app.train.result.is_some(), "{:?}", h.app.train.error);

    h.key('5');
    h.key('n');
    for _ in 0..4 {
        handle_event(
            &mut h.app,
            AppEvent::Key(KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE)),
        );
    }
    h.key('3');
    h.key('\n');
    h.key('s');
    h.until("the campaign", |a| {
        a.campaign.phase == CampaignPhase::Finished { stopped: false }
    });
    let s = h.app.campaign.tally.summary();
    assert_eq!(s.trials, 3);
    assert_eq!(s.confusion.0[1][1], 3);
    assert_eq!(s.outcomes.get(AttemptOutcome::Held), 3);
    assert_eq!(s.hold_rate, Some(1.0));
    let map = &h.app.live.map.recent;
    assert_eq!(map.len(), 3, "every attempt reaches the bin map");
    assert_eq!(map.back().map(|m| m.xy), Some([242.0, -60.0]));
    assert_eq!(h.fake.tasks_run.load(Ordering::SeqCst), 3);

    h.key('q');
    h.until("the shutdown", |a| a.exit);
    assert!(h.fake.shut.load(Ordering::SeqCst), "q shuts the rig down");
}

#[test]
fn a_picked_capture_asks_the_technician_and_waits_for_the_keys() {
    let mut h = Harness::new();
    h.until("the rig", |a| {
        a.rig.is_some() && a.capture.dataset.is_some()
    });
    h.key('3');
    h.key('p');
    h.until("the first question", |a| a.count_prompt.is_some());
    let q = h.app.count_prompt.as_ref().unwrap().question();
    assert!(
        q.starts_with("How many bolts are in the gripper? 0 / 1 / 2+"),
        "{q}"
    );
    // While the question is open, digits answer it instead of switching panes.
    h.key('1');
    assert_eq!(h.app.pane, ffpick::tui::Pane::Capture);
    assert!(h.app.count_prompt.is_none());
    h.until("the second question", |a| a.count_prompt.is_some());
    h.key('\x1b');
    h.until("the capture", |a| !a.capture.busy);
    assert_eq!(*h.fake.answers.lock().unwrap(), vec![Some(1), None]);
    assert!(h.app.count_prompt.is_none());
    h.key('q');
    h.until("the shutdown", |a| a.exit);
}

#[test]
fn run_loop_draws_and_quits_on_a_test_backend() {
    use ratatui::{Terminal, backend::TestBackend};
    let mut h = Harness::new();
    h.until("the rig", |a| a.rig.is_some());
    let (ktx, krx) = mpsc::channel();
    // Forward the workers' events, then a 'q', into the loop's one channel.
    let rx = std::mem::replace(&mut h.rx, krx);
    let fwd = ktx.clone();
    std::thread::spawn(move || {
        while let Ok(ev) = rx.recv() {
            if fwd.send(ev).is_err() {
                return;
            }
        }
    });
    ktx.send(AppEvent::Key(KeyEvent::new(
        KeyCode::Char('q'),
        KeyModifiers::NONE,
    )))
    .unwrap();
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let cmd = h.cmd.clone();
    run_loop(&mut term, &mut h.app, &h.rx, &mut |c| {
        let _ = cmd.send(c);
    })
    .unwrap();
    assert!(h.app.exit);
    assert!(h.fake.shut.load(Ordering::SeqCst));
    let screen = format!("{}", term.backend());
    assert!(screen.contains("[1 Live]"), "{screen}");
}

#[test]
fn at_one_times_the_tap_holds_samples_to_wall_time() {
    let (tx, _rx) = mpsc::channel();
    let control = ffpick::tui::shared::RunControl::default();
    let mut rig = TappedRig::new(
        fake_rig(Pose::at(250.0, -60.0, 50.0), Arc::default()),
        tx,
        control.clone(),
    );
    // As fast as possible: 200 ms of rig time in far less wall time.
    let t0 = Instant::now();
    for _ in 0..41 {
        rig.next_sample().unwrap();
    }
    assert!(
        t0.elapsed() < Duration::from_millis(150),
        "{:?}",
        t0.elapsed()
    );
    // 1×: 40 samples after the first are 200 ms of rig time, so at least that much wall time.
    control.set_realtime(true);
    let t0 = Instant::now();
    let first = rig.next_sample().unwrap().t;
    let mut last = first;
    for _ in 0..40 {
        last = rig.next_sample().unwrap().t;
    }
    let wall = t0.elapsed().as_secs_f64();
    assert!((last - first - 0.2).abs() < 1e-9);
    assert!(
        wall >= 0.2 - 1e-3,
        "{wall} s of wall time for 0.2 s of rig time"
    );
}

#[test]
fn a_rig_that_failed_to_open_opens_on_the_live_panes_o() {
    let mut h = Harness::with(
        "profiles/m6-sim.toml",
        Fake {
            refuse_opens: AtomicU32::new(1),
            ..Fake::default()
        },
    );
    h.until("the refusal", |a| a.rig.as_deref() == Some("no rig"));
    assert!(
        h.app.live.last.is_none(),
        "no samples without a rig: {:?}",
        h.app.live.last
    );
    let said = match &h.app.status {
        Some(ffpick::tui::app::Status::Error(e)) => e.clone(),
        other => panic!("{other:?}"),
    };
    assert!(
        said.contains("/dev/ttyUSB0: no such file or directory")
            && said.ends_with("press o on the Live pane to try again"),
        "{said}"
    );
    h.key('1');
    h.key('o');
    h.until("the rig", |a| a.rig.as_deref() == Some("fake rig"));
    h.until("idle samples", |a| a.live.last.is_some());
    h.key('o');
    assert!(
        matches!(&h.app.status, Some(ffpick::tui::app::Status::Error(e)) if e == "the rig is open"),
        "{:?}",
        h.app.status
    );
    h.key('q');
    h.until("the shutdown", |a| a.exit);
    assert!(h.fake.shut.load(Ordering::SeqCst));
}

/// A real rig's campaign stops after each task on the Campaign pane for the technician's count
/// of the output bin: a count is verified, Enter accepts the pipeline's reading unverified, Esc
/// skips — neither of those two is a success in the Table II row.
#[test]
fn a_real_rig_campaign_asks_what_landed_and_a_skip_is_unverified() {
    use ffpick::tui::app::CountPrompt;
    let mut h = Harness::on("profiles/m6-cobotta.toml");
    h.until("the rig", |a| a.rig.is_some());
    h.app.campaign.estimation = false;
    h.app.campaign.trials = 3;
    // The fake campaign needs a model; the fake training gives one.
    h.key('4');
    h.key('t');
    h.key('y');
    h.until("training", |a| !a.train.busy);
    h.key('5');
    h.key('s');
    let steps = [
        (0, '1', "placed 1 (counted)"),
        (1, '\n', "placed 1 (unverified)"),
        (2, '\x1b', "placed 1 (unverified)"),
    ];
    for (task, key, shown) in steps {
        h.until(
            "the bin question",
            |a| matches!(a.count_prompt, Some(CountPrompt::Bin { task: t, .. }) if t == task),
        );
        assert_eq!(
            h.app.pane,
            ffpick::tui::Pane::Campaign,
            "left the Campaign pane"
        );
        let q = h.app.count_prompt.as_ref().unwrap().question();
        assert!(
            q.starts_with(&format!("Task {task}: what landed in the output bin?")),
            "{q}"
        );
        h.key(key);
        let head = format!("#{task} ");
        h.until("the task line", |a| {
            a.campaign.log.iter().any(|l| l.starts_with(&head))
        });
        let line = h.app.campaign.log.iter().find(|l| l.starts_with(&head));
        assert!(line.unwrap().contains(shown), "{line:?}");
    }
    h.until("the campaign", |a| {
        a.campaign.phase == CampaignPhase::Finished { stopped: false }
    });
    let s = h.app.campaign.tally.summary();
    assert_eq!((s.trials, s.verified, s.unverified), (3, 1, 2));
    assert_eq!((s.scored, s.successes, s.success_rate), (1, 1, Some(1.0)));
    h.key('q');
    h.until("the worker to stop", |a| a.exit);
}
