//! Every pane, the help and the messages view drawn on a `TestBackend` at 80×24, 120×40 and
//! 60×18 (below the minimum: the "too small" notice), from fixed (seedless, synthetic)
//! state, so any layout change shows up in review.

use ffpick::pipeline::AttemptOutcome;
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::LinkHealth;
use ffpick::sensor::{FingerReading, Sample};
use ffpick::trace::Trace;
use ffpick::tui::app::{Action, Pane};
use ffpick::tui::event::AppEvent;
use ffpick::tui::messages::Stamp;
use ffpick::tui::view::{CapturedView, DatasetView, TrainView, plan_rows};
use ffpick::tui::{App, apply_event, ui, update};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use crate::tui_common;

const SIZES: [(u16, u16); 3] = [(80, 24), (120, 40), (60, 18)];

fn sample(k: u64) -> Sample {
    let t = k as f64 * 0.005;
    let ring = (2.0 * std::f64::consts::PI * 8.0 * t).sin() * (-t * 0.8).exp();
    let q = |v: f64, step: f64| (v / step).round() * step;
    let f1 = FingerReading {
        t1: q(1.2 + 0.2 * ring, 0.1),
        t2: q((3.0 * ring).clamp(-4.0, 4.0), 0.1),
        d: q(0.62, 0.01),
    };
    let f2 = FingerReading {
        t1: q(-1.1 - 0.2 * ring, 0.1),
        t2: q((4.6 * ring).clamp(-4.0, 4.0), 0.1),
        d: q(0.55, 0.01),
    };
    // t22 clamps at the start of the ringing: show the saturation marker.
    let saturated = if f2.t2.abs() >= 4.0 { 1 << 3 } else { 0 };
    Sample {
        seq: k,
        t,
        fingers: [f1, f2],
        saturated,
    }
}

/// finger 1 pushed hard: t11 and d1 at the ends of their ranges.
fn saturated(k: u64) -> Sample {
    let mut s = sample(k);
    s.fingers[0].t1 = 4.0;
    s.fingers[0].d = 2.0;
    s.saturated = 1 | 1 << 4;
    s
}

fn base() -> App {
    let mut app = App::new(Profile::load("profiles/m6-sim.toml").unwrap());
    app.messages.stamp = Stamp::Fixed("12:00:00".into());
    apply_event(
        &mut app,
        AppEvent::RigReady {
            describe: "sim M6 60 bolts seed 1".into(),
        },
    );
    apply_event(
        &mut app,
        AppEvent::Samples {
            samples: (0..600).map(sample).chain([saturated(600)]).collect(),
            pose: Pose {
                rx: 0.4,
                rz: -1.2,
                ..Pose::at(252.3, -58.1, 21.7)
            },
            health: LinkHealth::default(),
        },
    );
    apply_event(&mut app, AppEvent::Phase("lift (task 2, attempt 1)".into()));
    app
}

fn render(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| ui::draw(f, app)).unwrap();
    t
}

fn snap(name: &str, app: &App) {
    for (w, h) in SIZES {
        let t = render(app, w, h);
        insta::assert_snapshot!(format!("{name}_{w}x{h}"), t.backend());
    }
}

/// 34 attempts spread over the 90 × 70 mm bin centred at (250, −60), every class; the map keeps
/// the last 30.
fn attempts(app: &mut App) {
    for i in 0..34u32 {
        apply_event(
            app,
            AppEvent::AttemptEnded {
                start_xy: [
                    212.0 + f64::from(i * 37 % 76),
                    -88.0 + f64::from(i * 23 % 56),
                ],
                outcome: AttemptOutcome::ALL[(i * 3 % 7) as usize],
            },
        );
    }
}

#[test]
fn live_pane() {
    let mut app = base();
    attempts(&mut app);
    assert_eq!(app.live.map.recent.len(), 30);
    snap("live", &app);
    // The l2 chart and a real link's health.
    update(&mut app, Action::CycleChannel);
    for _ in 0..5 {
        update(&mut app, Action::CycleChannel);
    }
    apply_event(
        &mut app,
        AppEvent::Samples {
            samples: vec![sample(600)],
            pose: Pose::at(250.0, -60.0, 45.0),
            health: LinkHealth {
                frames_ok: 120_431,
                frames_malformed: 2,
                frames_out_of_range: 0,
                frames_dropped: 1,
                rate_hz: 199.8,
                jitter_p50_ms: 0.05,
                jitter_p99_ms: 0.41,
                jitter_max_ms: 1.9,
                missed_cycles: 0,
            },
        },
    );
    snap("live_l2_real_link", &app);
}

#[test]
fn gains_pane() {
    let mut app = base();
    update(&mut app, Action::Goto(Pane::Gains));
    update(&mut app, Action::Down);
    update(&mut app, Action::Nudge(1));
    update(&mut app, Action::Down);
    update(&mut app, Action::Edit);
    update(&mut app, Action::Backspace);
    update(&mut app, Action::Backspace);
    update(&mut app, Action::Backspace);
    update(&mut app, Action::Char('-'));
    update(&mut app, Action::Char('1'));
    update(&mut app, Action::Submit);
    snap("gains_refused", &app);
}

fn dataset(have: &[u32]) -> DatasetView {
    let mut rows = plan_rows(&ffpick::dataset::Plan::paper());
    for (r, h) in rows.iter_mut().zip(have) {
        r.have = *h;
    }
    DatasetView {
        name: "m6-sim".into(),
        total: have.iter().sum(),
        picked: None,
        rows,
    }
}

#[test]
fn capture_pane() {
    let mut app = base();
    update(&mut app, Action::Goto(Pane::Capture));
    snap("capture_empty", &app);
    apply_event(&mut app, AppEvent::Dataset(dataset(&[20, 5, 5, 2, 0, 0])));
    let mut trace = Trace::new(0.005);
    for k in 0..320 {
        trace.push(&sample(k));
    }
    apply_event(
        &mut app,
        AppEvent::Captured(CapturedView {
            label: "1 bolt, pose 3 (shaft grasped, bolt horizontal)".into(),
            id: "s0032".into(),
            trace,
        }),
    );
    apply_event(
        &mut app,
        AppEvent::PickProgress(ffpick::tui::view::PickProgress {
            added: 4,
            of: 10,
            classes: [1, 3, 0],
        }),
    );
    snap("capture", &app);
}

#[test]
fn train_pane() {
    let mut app = base();
    update(&mut app, Action::Goto(Pane::Train));
    snap("train_none", &app);
    apply_event(
        &mut app,
        AppEvent::ModelLoaded {
            hash: "51c2d0e49f3ab817".into(),
            note: None,
        },
    );
    snap("train_loaded_without_note", &app);
    apply_event(&mut app, AppEvent::Dataset(dataset(&[20, 5, 5, 5, 5, 20])));
    apply_event(
        &mut app,
        AppEvent::Trained(TrainView {
            samples: 60,
            test_accuracy: 14.0 / 15.0,
            cv_accuracy: 0.95,
            confusion: [[5, 0, 0], [0, 4, 1], [0, 0, 5]],
            c: 10.0,
            gamma: 0.05,
            model_path: "recordings/models/m6-sim.model.json".into(),
            model_hash: "9f3a51c2d0e4b817".into(),
            picked_accuracy: Some(0.875),
            dataset: "m6-sim".into(),
            trained_at: "2026-12-24T12:00:00Z".into(),
        }),
    );
    snap("train", &app);
}

#[test]
fn campaign_pane() {
    let mut app = base();
    update(&mut app, Action::Goto(Pane::Campaign));
    snap("campaign_idle", &app);
    update(&mut app, Action::CampaignStart);
    apply_event(
        &mut app,
        AppEvent::CampaignStarted {
            dir: "recordings/campaigns/m6-sim-est-s1".into(),
            trials: 200,
            estimation: true,
        },
    );
    use AttemptOutcome::*;
    for i in 0..12u32 {
        let placed = if i == 7 { 2 } else { 1 };
        let xy = [250.0, -60.0];
        let mut tries = Vec::new();
        // The failures before the pick that held, a different mix per task.
        if i % 3 == 0 {
            tries.push(tui_common::attempt(xy, ClosedOnAir, None));
        }
        if i % 5 == 1 {
            tries.push(tui_common::attempt(xy, RodeOver, None));
        }
        for (at, o) in [
            (4, NoContact),
            (9, SqueezedThenLost),
            (10, OneFinger),
            (2, FeedbackTimeout),
        ] {
            if i == at {
                tries.push(tui_common::attempt(xy, o, None));
            }
        }
        if i % 4 == 3 && i != 7 {
            tries.push(tui_common::attempt(xy, Held, Some((2, 2))));
        }
        let est = if i == 7 { (1, 2) } else { (1, 1) };
        tries.push(tui_common::attempt(xy, Held, Some(est)));
        apply_event(
            &mut app,
            AppEvent::CampaignTask {
                index: i,
                outcome: Box::new(tui_common::task(14.0 + (i % 5) as f64 * 1.3, placed, tries)),
                wall_s: 0.9 * (i + 1) as f64,
            },
        );
    }
    let s = app.campaign.tally.summary();
    // 12 held picks + 2 held two (retried), 4 on air, 3 rode over, 1 each of the others.
    assert_eq!(s.outcomes.get(Held), 14);
    assert_eq!(s.outcomes.total(), 14 + 4 + 3 + 4);
    assert_eq!(s.hold_rate, Some(14.0 / 24.0));
    snap("campaign_running", &app);
}

#[test]
fn help_overlay() {
    let mut app = base();
    update(&mut app, Action::ToggleHelp);
    snap("help", &app);
}

#[test]
fn help_scrolls_to_its_last_row() {
    let mut app = base();
    update(&mut app, Action::ToggleHelp);
    update(&mut app, Action::Scroll(1000));
    let t = render(&app, 80, 24);
    let screen = format!("{:?}", t.backend());
    let (_, _, last) = ffpick::tui::keymap::HELP.last().unwrap();
    assert!(screen.contains(last), "{screen}");
    snap("help_scrolled", &app);
}

/// A 300-character error: cut in the banner (which says so), whole in the messages view.
#[test]
fn messages_view_shows_a_long_error_whole() {
    let mut app = base();
    let words = "the sensor link on /dev/ttyUSB0 did not answer within the timeout; are the \
                 TK-01s plugged in, or is ffpick sim-cobotta running? ";
    let long: String = words.chars().cycle().take(300).collect::<String>() + "END";
    apply_event(
        &mut app,
        AppEvent::JobEnded {
            job: ffpick::tui::event::Job::Rig,
            error: Some(long.clone()),
        },
    );
    apply_event(&mut app, AppEvent::Notice("a later notice".into()));
    snap("error_banner", &app);
    update(&mut app, Action::ToggleMessages);
    assert_eq!(
        app.messages.banner, None,
        "reading the messages acknowledges the banner"
    );
    let t = render(&app, 80, 24);
    // The view's inside, row by row (the wrap breaks lines at spaces).
    let buf = t.backend().buffer();
    let rows: Vec<String> = (0..24)
        .map(|y| (1..79).map(|x| buf[(x, y)].symbol()).collect::<String>())
        .collect();
    let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let inside = words(&rows.join(" "));
    assert!(
        inside.contains(&words(&format!("ERROR rig: {long}"))),
        "{inside}"
    );
    snap("messages", &app);
}
