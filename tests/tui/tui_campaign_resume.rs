//! Resume from the Campaign pane: a record stopped after its first tasks is listed, `c` picks
//! it, `s` carries it on through the TUI's campaign service (on the pile test rig), and the
//! finished record holds the same tasks as a clean run of the same campaign.

use crate::common::pile_rig::{FreqEstimator, PileRig, small_campaign};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::app::Workspace;
use ffpick::profile::Profile;
use ffpick::tui::event::AppEvent;
use ffpick::tui::library_services::RealServices;
use ffpick::tui::rig_handle::{SharedRig, TappedRig};
use ffpick::tui::services::{CampaignCtx, Services};
use ffpick::tui::shared::{LiveProfile, ModelSlot, RunControl};
use ffpick::tui::state::CampaignPhase;
use ffpick::tui::{App, Command, handle_event};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

const TRIALS: u32 = 4;

fn key(app: &mut App, code: KeyCode) {
    handle_event(app, AppEvent::Key(KeyEvent::new(code, KeyModifiers::NONE)));
}

/// Run one campaign through the TUI's service in workspace `root`; `stop_after` tasks seen, the
/// UI's stop is pressed (the task in flight still finishes). The events, in order.
fn run(
    root: &Path,
    profile: &Profile,
    control: &RunControl,
    resume: Option<PathBuf>,
    stop_after: Option<usize>,
) -> Receiver<AppEvent> {
    let (tx, rx) = channel();
    let (fwd, out) = channel();
    let model = ModelSlot::default();
    model.set(Arc::new(FreqEstimator::new(profile)));
    let rig = SharedRig::new(TappedRig::new(
        Box::new(PileRig::new(profile)),
        tx.clone(),
        control.clone(),
    ));
    let ctx = CampaignCtx {
        trials: TRIALS,
        estimation: true,
        seed: profile.campaign().seed,
        resume,
        profile: LiveProfile::new(profile.clone()),
        model,
        control: control.clone(),
        events: tx,
        ask_bin: None,
    };
    let watcher = {
        let control = control.clone();
        std::thread::spawn(move || {
            let mut tasks = 0;
            for ev in rx {
                if matches!(ev, AppEvent::CampaignTask { .. }) {
                    tasks += 1;
                    if Some(tasks) == stop_after {
                        control.stop();
                    }
                }
                let _ = fwd.send(ev);
            }
        })
    };
    RealServices::at(Workspace::at(root))
        .campaign(rig, &ctx)
        .unwrap();
    drop(ctx);
    watcher.join().unwrap();
    out
}

fn finished_dir(events: &Receiver<AppEvent>, app: Option<&mut App>) -> PathBuf {
    let mut dir = None;
    let mut app = app;
    for ev in events.try_iter() {
        if let AppEvent::CampaignFinished { dir: d, .. } = &ev {
            dir = Some(d.clone());
        }
        if let Some(a) = app.as_deref_mut() {
            handle_event(a, ev);
        }
    }
    dir.expect("the campaign finished")
}

#[test]
fn the_pane_resumes_a_stopped_record_to_the_same_tasks_as_a_clean_run() {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tui-campaign-resume");
    let _ = std::fs::remove_dir_all(&base);
    let profile = small_campaign("m6-sim", TRIALS, true);
    let clean_root = base.join("clean");
    let clean = finished_dir(
        &run(&clean_root, &profile, &RunControl::default(), None, None),
        None,
    );

    let root = base.join("resumed");
    let stopped = finished_dir(
        &run(&root, &profile, &RunControl::default(), None, Some(1)),
        None,
    );
    let partial = ffpick::records::open(&stopped).unwrap();
    assert!(
        (1..TRIALS as usize).contains(&partial.tasks.len()),
        "stopped early: {} tasks",
        partial.tasks.len()
    );

    // The pane lists it; c chooses it; s asks the worker to resume it.
    let services = RealServices::at(Workspace::at(&root));
    let mut app = App::new(profile.clone());
    handle_event(
        &mut app,
        AppEvent::Incomplete(services.incomplete(&profile)),
    );
    assert_eq!(app.campaign.incomplete.len(), 1);
    key(&mut app, KeyCode::Char('5'));
    key(&mut app, KeyCode::Char('c'));
    assert_eq!(
        app.campaign.resuming().map(|r| r.dir.clone()),
        Some(stopped.clone())
    );
    key(&mut app, KeyCode::Char('s'));
    let cmds: Vec<Command> = app.outbox.drain(..).collect();
    let [Command::StartCampaign { resume, .. }] = &cmds[..] else {
        panic!("{cmds:?}")
    };
    assert_eq!(resume.as_ref(), Some(&stopped));
    let events = run(&root, &profile, &app.control, resume.clone(), None);
    let dir = finished_dir(&events, Some(&mut app));
    assert_eq!(dir, stopped);
    assert_eq!(
        app.campaign.phase,
        CampaignPhase::Finished { stopped: false }
    );
    assert_eq!(app.campaign.tally.tasks(), u64::from(TRIALS));

    let (a, b) = (
        ffpick::records::open(&clean).unwrap(),
        ffpick::records::open(&stopped).unwrap(),
    );
    assert!(b.is_complete());
    let outcomes = |r: &ffpick::records::Record| {
        r.tasks
            .iter()
            .map(|t| t.outcome.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(outcomes(&a), outcomes(&b), "the same tasks as a clean run");
    assert_eq!(a.summary(), b.summary());
    assert!(services.incomplete(&profile).is_empty());
    let _ = std::fs::remove_dir_all(&base);
}
