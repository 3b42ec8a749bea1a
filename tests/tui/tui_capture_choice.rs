//! Capture by choice on the sim: with the paper's plan complete, the keys choose class 2 and
//! pose 3, Space asks whether to go beyond the plan, and yes captures exactly that sample on
//! the simulated rig through the library (as the rig worker does).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::app::Workspace;
use ffpick::dataset::{Labels, Plan};
use ffpick::profile::Profile;
use ffpick::rig::GraspPose;
use ffpick::sensor::{FingerReading, Sample};
use ffpick::trace::Trace;
use ffpick::tui::app::Confirm;
use ffpick::tui::event::{AppEvent, Job};
use ffpick::tui::library_services::RealServices;
use ffpick::tui::services::Services;
use ffpick::tui::{App, Command, handle_event};
use std::path::PathBuf;

fn key(app: &mut App, code: KeyCode) {
    handle_event(app, AppEvent::Key(KeyEvent::new(code, KeyModifiers::NONE)));
}

/// A short synthetic trace: the plan only counts labels.
fn trace(profile: &Profile) -> Trace {
    let mut t = Trace::new(profile.period_s());
    let f = FingerReading {
        t1: 0.1,
        t2: -0.1,
        d: 0.5,
    };
    for k in 0..40u64 {
        t.push(&Sample {
            seq: k,
            t: k as f64 * profile.period_s(),
            fingers: [f, f],
            saturated: 0,
        });
    }
    t
}

#[test]
fn class_2_pose_3_beyond_a_complete_plan_on_the_sim() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tui-capture-choice");
    let _ = std::fs::remove_dir_all(&root);
    let profile = Profile::load("profiles/m6-sim.toml").unwrap();
    let ws = Workspace::at(&root);
    let mut ds = ws.dataset(&profile, None).unwrap();
    for cell in Plan::paper().cells {
        for _ in 0..cell.target {
            let labels = Labels::new(&profile, cell.count, cell.pose, "test");
            ds.append(&trace(&profile), &labels).unwrap();
        }
    }
    assert_eq!(ds.plan().next(), None, "the plan is complete");
    let services = RealServices::at(ws);
    let mut app = App::new(profile.clone());
    handle_event(
        &mut app,
        AppEvent::Dataset(services.dataset(&profile).unwrap()),
    );
    let total = app.capture.dataset.as_ref().unwrap().total;

    key(&mut app, KeyCode::Char('3'));
    key(&mut app, KeyCode::Char(' '));
    assert!(
        app.outbox.is_empty(),
        "a complete plan takes nothing by itself"
    );
    for _ in 0..3 {
        key(&mut app, KeyCode::Char('b')); // 0, 1, 2 bolts
    }
    for _ in 0..3 {
        key(&mut app, KeyCode::Char('o')); // pose 1, 2, 3
    }
    let pose = Some(GraspPose::ALL[2]);
    assert_eq!(app.capture.choice, Some((2, pose)));
    key(&mut app, KeyCode::Char(' '));
    assert_eq!(app.confirm, Some(Confirm::BeyondPlan { count: 2, pose }));
    key(&mut app, KeyCode::Char('y'));
    let cmds: Vec<Command> = app.outbox.drain(..).collect();
    assert_eq!(cmds, [Command::Capture { count: 2, pose }]);

    // What the rig worker does with it, on the simulated rig.
    let mut rig = services.open_rig(&profile).unwrap();
    let (captured, view) = services.capture(&mut *rig, &profile, 2, pose).unwrap();
    handle_event(&mut app, AppEvent::Captured(captured));
    handle_event(&mut app, AppEvent::Dataset(view));
    handle_event(
        &mut app,
        AppEvent::JobEnded {
            job: Job::Capture,
            error: None,
        },
    );
    assert_eq!(app.capture.dataset.as_ref().unwrap().total, total + 1);
    let ds = Workspace::at(&root).dataset(&profile, None).unwrap();
    let newest = ds.entries().last().unwrap();
    assert_eq!(newest.count(), 2);
    assert_eq!(newest.grasp_pose(), pose);
    let shown = app
        .capture
        .last
        .as_ref()
        .expect("the Last trace is the new sample");
    assert_eq!(shown.id, newest.file);

    // A discard (asked first) takes it out, and the Last trace with it.
    key(&mut app, KeyCode::Char('x'));
    key(&mut app, KeyCode::Char('y'));
    assert_eq!(
        app.outbox.drain(..).collect::<Vec<_>>(),
        [Command::DiscardLast]
    );
    let (_, view) = services.discard_last(&profile).unwrap();
    handle_event(&mut app, AppEvent::Dataset(view));
    handle_event(
        &mut app,
        AppEvent::JobEnded {
            job: Job::Discard,
            error: None,
        },
    );
    assert!(app.capture.last.is_none());
    assert_eq!(app.capture.dataset.as_ref().unwrap().total, total);
    let _ = std::fs::remove_dir_all(&root);
}
