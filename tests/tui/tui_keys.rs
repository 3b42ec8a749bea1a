//! Key handling without a terminal: keys → actions → state and worker commands.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::pipeline::{AttemptOutcome, TaskOutcome};
use ffpick::profile::{Gain, Profile};
use ffpick::tui::app::{Confirm, InputTarget, Status};
use ffpick::tui::event::AppEvent;
use ffpick::tui::state::CampaignPhase;
use ffpick::tui::{App, Command, Pane, handle_event};
use std::path::PathBuf;

use crate::tui_common;

fn app() -> App {
    App::new(Profile::load("profiles/m6-sim.toml").unwrap())
}

/// A value for `gain` that the shipped profile does not hold: `shipped + 0.01`, as typed.
fn other_than_shipped(a: &App, gain: Gain) -> (String, f64) {
    let typed = format!("{:.4}", a.profile.gain(gain) + 0.01);
    let v: f64 = typed.parse().unwrap();
    assert_ne!(v, a.profile.gain(gain));
    (typed, v)
}

fn key(app: &mut App, code: KeyCode) {
    handle_event(app, AppEvent::Key(KeyEvent::new(code, KeyModifiers::NONE)));
}

fn chars(app: &mut App, s: &str) {
    for c in s.chars() {
        key(app, KeyCode::Char(c));
    }
}

/// Open the selected gain's field, clear it, type `v`, press Enter.
fn type_gain(app: &mut App, v: &str) {
    key(app, KeyCode::Enter);
    for _ in 0..20 {
        key(app, KeyCode::Backspace);
    }
    chars(app, v);
    key(app, KeyCode::Enter);
}

#[test]
fn typing_a_gain_reaches_the_shared_profile() {
    let mut a = app();
    key(&mut a, KeyCode::Char('2'));
    assert_eq!(a.pane, Pane::Gains);
    key(&mut a, KeyCode::Down); // ky
    let (typed, v) = other_than_shipped(&a, Gain::Ky);
    type_gain(&mut a, &typed);
    assert!(a.input.is_none());
    assert_eq!(a.profile.gain(Gain::Ky), v);
    // The worker's handle sees it at once.
    assert_eq!(a.live_profile.get().gain(Gain::Ky), v);
    assert!(a.live_profile.version() > 0);
    assert!(a.gains.unsaved);
}

#[test]
fn nudging_moves_by_one_step() {
    let mut a = app();
    key(&mut a, KeyCode::Char('2'));
    let kx = a.profile.gain(Gain::Kx);
    key(&mut a, KeyCode::Char('+'));
    key(&mut a, KeyCode::Char('+'));
    key(&mut a, KeyCode::Char('-'));
    // One step up, whatever the shipped value is; the workers see the same value.
    let step = ffpick::tui::tuning::nudge_step(Gain::Kx);
    let now = a.profile.gain(Gain::Kx);
    assert!((now - (kx + step)).abs() < 1e-12, "{kx} + {step} -> {now}");
    assert_eq!(a.live_profile.get().gain(Gain::Kx), now);
}

#[test]
fn a_bad_value_is_refused_with_the_reason() {
    let mut a = app();
    key(&mut a, KeyCode::Char('2'));
    key(&mut a, KeyCode::Down);
    key(&mut a, KeyCode::Down); // kz
    let before = a.profile.gain(Gain::Kz);
    type_gain(&mut a, "-1");
    assert_eq!(
        a.profile.gain(Gain::Kz),
        before,
        "a refused value changes nothing"
    );
    assert_eq!(a.live_profile.get().gain(Gain::Kz), before);
    let reason = a.gains.refusal.clone().expect("a reason");
    assert!(reason.contains("control.kz"), "{reason}");
    assert!(matches!(&a.status, Some(Status::Error(e)) if e.contains("refused")));
    // The field stays open for a correction; Esc leaves it.
    assert!(matches!(
        a.input.as_ref().map(|i| &i.target),
        Some(InputTarget::Key(k)) if k == "control.kz"
    ));
    key(&mut a, KeyCode::Esc);
    assert!(a.input.is_none());

    // Not a number at all.
    type_gain(&mut a, "fast");
    assert!(a.gains.refusal.as_deref().unwrap().contains("not a number"));
    assert_eq!(a.profile.gain(Gain::Kz), before);
}

#[test]
fn nudging_below_zero_is_refused() {
    let mut a = app();
    key(&mut a, KeyCode::Char('2'));
    for _ in 0..4 {
        key(&mut a, KeyCode::Down); // krz
    }
    let shipped = a.profile.gain(Gain::Krz);
    assert!(
        shipped > 0.0,
        "the test needs a positive krz, got {shipped}"
    );
    // Two presses more than it takes to reach zero.
    let presses = (shipped / ffpick::tui::tuning::nudge_step(Gain::Krz)).ceil() as usize + 2;
    for _ in 0..presses {
        key(&mut a, KeyCode::Char('-'));
    }
    let now = a.profile.gain(Gain::Krz);
    assert!((0.0..shipped).contains(&now), "{shipped} -> {now}");
    assert!(a.gains.refusal.is_some());
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ffpick-tui-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Do what the file-jobs thread does with the app's save requests, and apply its answers.
fn run_saves(app: &mut App) {
    let services = ffpick::tui::library_services::RealServices::default();
    let saves: Vec<Command> = app
        .outbox
        .iter()
        .filter(|c| matches!(c, Command::SaveProfile { .. }))
        .cloned()
        .collect();
    app.outbox
        .retain(|c| !matches!(c, Command::SaveProfile { .. }));
    for c in saves {
        let Command::SaveProfile {
            profile,
            path,
            overwrite,
        } = c
        else {
            unreachable!("filtered above")
        };
        for ev in ffpick::tui::worker::save_profile_job(&services, &profile, &path, overwrite) {
            handle_event(app, ev);
        }
    }
}

/// `s`, replace the proposed file name by `path`, Enter; the save runs.
fn save_as(app: &mut App, path: &std::path::Path) {
    let before = std::fs::read(path).ok();
    key(app, KeyCode::Char('s'));
    assert!(app.input.as_ref().unwrap().buffer.ends_with("-tuned.toml"));
    for _ in 0..300 {
        key(app, KeyCode::Backspace);
    }
    chars(app, path.to_str().unwrap());
    key(app, KeyCode::Enter);
    assert!(
        app.outbox
            .iter()
            .any(|c| matches!(c, Command::SaveProfile { .. })),
        "the UI thread asks for the save"
    );
    assert_eq!(
        std::fs::read(path).ok(),
        before,
        "the UI thread wrote the file itself"
    );
    run_saves(app);
}

#[test]
fn save_writes_a_profile_that_loads_and_asks_before_overwriting() {
    let dir = tmp_dir("save");
    let path = dir.join("tuned.toml");
    let mut a = app();
    key(&mut a, KeyCode::Char('2'));
    let (typed, kx) = other_than_shipped(&a, Gain::Kx);
    type_gain(&mut a, &typed);
    save_as(&mut a, &path);
    let saved = Profile::load(&path).expect("the saved profile validates");
    let check = std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["check", "-q"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(check.status.success(), "ffpick check: {check:?}");
    assert_eq!(saved.gain(Gain::Kx), kx);
    assert!(!a.gains.unsaved);
    assert_eq!(a.profile.source, path);

    // In place: the file exists, so it asks; "n" keeps the file, "y" writes.
    key(&mut a, KeyCode::Char('+'));
    let nudged = a.profile.gain(Gain::Kx);
    let step = ffpick::tui::tuning::nudge_step(Gain::Kx);
    assert!(
        (nudged - (kx + step)).abs() < 1e-12,
        "{kx} + {step} -> {nudged}"
    );
    save_as(&mut a, &path);
    assert_eq!(a.confirm, Some(Confirm::Overwrite(path.clone())));
    key(&mut a, KeyCode::Char('n'));
    assert_eq!(Profile::load(&path).unwrap().gain(Gain::Kx), kx);
    save_as(&mut a, &path);
    key(&mut a, KeyCode::Char('y'));
    run_saves(&mut a);
    assert_eq!(Profile::load(&path).unwrap().gain(Gain::Kx), nudged);
    let _ = std::fs::remove_dir_all(&dir);
}

fn task(placed: u32) -> Box<TaskOutcome> {
    let a = tui_common::attempt([250.0, -60.0], AttemptOutcome::Held, Some((placed, placed)));
    Box::new(tui_common::task(12.0, placed, vec![a]))
}

#[test]
fn start_pause_and_stop_a_campaign() {
    let mut a = app();
    key(&mut a, KeyCode::Char('5'));
    assert_eq!(a.pane, Pane::Campaign);
    key(&mut a, KeyCode::Char('n'));
    for _ in 0..5 {
        key(&mut a, KeyCode::Backspace);
    }
    chars(&mut a, "3");
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Char('e')); // without estimation
    key(&mut a, KeyCode::Char('s'));
    assert_eq!(
        a.outbox,
        vec![Command::StartCampaign {
            trials: 3,
            estimation: false,
            seed: a.profile.campaign().seed,
            resume: None,
        }]
    );
    assert_eq!(a.campaign.phase, CampaignPhase::Starting);
    a.outbox.clear();
    // A second start while running does nothing.
    key(&mut a, KeyCode::Char('s'));
    assert!(a.outbox.is_empty());
    handle_event(
        &mut a,
        AppEvent::CampaignStarted {
            dir: "recordings/campaigns/x".into(),
            trials: 3,
            estimation: false,
        },
    );
    assert_eq!(a.campaign.phase, CampaignPhase::Running);
    handle_event(
        &mut a,
        AppEvent::CampaignTask {
            index: 0,
            outcome: task(1),
            wall_s: 2.0,
        },
    );
    assert_eq!(a.campaign.eta(), Some((4.0, false)));
    key(&mut a, KeyCode::Char('p'));
    assert!(a.control.is_paused());
    assert_eq!(a.campaign.phase, CampaignPhase::Paused);
    key(&mut a, KeyCode::Char('p'));
    assert!(!a.control.is_paused());
    key(&mut a, KeyCode::Char('x'));
    assert!(a.control.is_stopped());
    assert!(
        !a.control.is_aborted(),
        "stop lets the task in flight finish"
    );
    assert_eq!(a.campaign.phase, CampaignPhase::Stopping);
    handle_event(
        &mut a,
        AppEvent::CampaignTask {
            index: 1,
            outcome: task(2),
            wall_s: 4.0,
        },
    );
    handle_event(
        &mut a,
        AppEvent::CampaignFinished {
            dir: "recordings/campaigns/x".into(),
            stopped: true,
        },
    );
    assert_eq!(a.campaign.phase, CampaignPhase::Finished { stopped: true });
    let s = a.campaign.tally.summary();
    assert_eq!(
        (s.trials, s.successes, s.placed.one, s.placed.multiple),
        (2, 1, 1, 1)
    );
    assert_eq!(s.confusion.0[1][1] + s.confusion.0[2][2], 2);
    assert_eq!(s.success_rate, Some(0.5));
    assert_eq!(s.outcomes.get(AttemptOutcome::Held), 2);
}

#[test]
fn q_halts_through_the_worker_and_asks_while_busy() {
    let mut a = app();
    key(&mut a, KeyCode::Char('5'));
    key(&mut a, KeyCode::Char('s'));
    a.outbox.clear();
    key(&mut a, KeyCode::Char('q'));
    assert_eq!(a.confirm, Some(Confirm::QuitWhileBusy));
    key(&mut a, KeyCode::Esc);
    assert!(!a.quitting);
    key(&mut a, KeyCode::Char('q'));
    key(&mut a, KeyCode::Char('y'));
    assert!(a.quitting && a.control.is_aborted());
    assert_eq!(a.outbox, vec![Command::Shutdown]);
    assert!(!a.exit, "waits for the rig to be shut down");
    handle_event(&mut a, AppEvent::WorkerStopped);
    assert!(a.exit);
}

#[test]
fn help_overlay_and_pane_keys() {
    let mut a = app();
    key(&mut a, KeyCode::Char('?'));
    assert!(a.help);
    key(&mut a, KeyCode::Char('2')); // ignored under the overlay
    assert_eq!(a.pane, Pane::Live);
    key(&mut a, KeyCode::Esc);
    assert!(!a.help);
    key(&mut a, KeyCode::Tab);
    assert_eq!(a.pane, Pane::Gains);
    key(&mut a, KeyCode::BackTab);
    key(&mut a, KeyCode::BackTab);
    assert_eq!(a.pane, Pane::Campaign);
    // Ctrl-C quits like q.
    handle_event(
        &mut a,
        AppEvent::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
    );
    assert!(a.quitting);
}

#[test]
fn capture_keys_follow_the_plan() {
    use ffpick::tui::view::{DatasetView, plan_rows};
    let mut a = app();
    key(&mut a, KeyCode::Char('3'));
    key(&mut a, KeyCode::Char(' '));
    assert!(a.outbox.is_empty(), "no dataset yet");
    let mut rows = plan_rows(&ffpick::dataset::Plan::paper());
    rows[0].have = 20;
    rows[1].have = 2;
    handle_event(
        &mut a,
        AppEvent::Dataset(DatasetView {
            name: "m6-sim".into(),
            rows,
            total: 22,
            picked: None,
        }),
    );
    key(&mut a, KeyCode::Char(' '));
    assert_eq!(
        a.outbox,
        vec![Command::Capture {
            count: 1,
            pose: Some(ffpick::rig::GraspPose::HeadHorizontal)
        }]
    );
    // Busy: the next key is refused until the capture ends.
    key(&mut a, KeyCode::Char('x'));
    assert_eq!(a.outbox.len(), 1);
    handle_event(
        &mut a,
        AppEvent::JobEnded {
            job: ffpick::tui::event::Job::Capture,
            error: None,
        },
    );
    // A discard asks first; n keeps the sample, y discards it; u asks for it back.
    key(&mut a, KeyCode::Char('x'));
    assert_eq!(a.outbox.len(), 1);
    assert_eq!(a.confirm, Some(Confirm::Discard("m6-sim".into())));
    assert!(
        a.confirm
            .as_ref()
            .unwrap()
            .question()
            .contains("u puts it back"),
        "{}",
        a.confirm.as_ref().unwrap().question()
    );
    key(&mut a, KeyCode::Char('n'));
    assert_eq!((a.outbox.len(), a.confirm.is_none()), (1, true));
    key(&mut a, KeyCode::Char('x'));
    key(&mut a, KeyCode::Char('y'));
    assert_eq!(a.outbox.last(), Some(&Command::DiscardLast));
    assert!(a.capture.busy);
    handle_event(
        &mut a,
        AppEvent::JobEnded {
            job: ffpick::tui::event::Job::Discard,
            error: None,
        },
    );
    key(&mut a, KeyCode::Char('u'));
    assert_eq!(a.outbox.last(), Some(&Command::UndoDiscard));
}

#[test]
fn retraining_asks_before_replacing_the_model_in_use_and_b_rolls_back() {
    let mut a = app();
    key(&mut a, KeyCode::Char('4'));
    key(&mut a, KeyCode::Char('t'));
    assert!(a.outbox.is_empty(), "trained without asking");
    let q = a.confirm.as_ref().expect("a question").question();
    assert!(
        q.contains("recordings/models/m6-sim.model.json") && q.contains("b rolls back"),
        "{q}"
    );
    key(&mut a, KeyCode::Esc);
    assert!(a.outbox.is_empty() && !a.train.busy);
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Char('y'));
    assert_eq!(a.outbox, vec![Command::Train]);
    assert!(a.train.busy);
    handle_event(
        &mut a,
        AppEvent::JobEnded {
            job: ffpick::tui::event::Job::Train,
            error: None,
        },
    );
    key(&mut a, KeyCode::Char('b'));
    assert_eq!(a.outbox.last(), Some(&Command::RollbackModel));
    assert!(a.train.busy);
}

#[test]
fn r_toggles_one_times_real_time_on_the_sim() {
    let mut a = app();
    assert!(!a.realtime && !a.control.is_realtime());
    key(&mut a, KeyCode::Char('r'));
    assert!(a.realtime, "on from the Live pane");
    assert!(a.control.is_realtime(), "the rig worker's flag follows");
    assert_eq!(ffpick::tui::pacing::label(&a), Some("1× real time"));
    // Any pane; a campaign start keeps the pace.
    key(&mut a, KeyCode::Char('5'));
    key(&mut a, KeyCode::Char('s'));
    assert!(a.control.is_realtime());
    key(&mut a, KeyCode::Char('r'));
    assert!(!a.realtime && !a.control.is_realtime());
    assert_eq!(ffpick::tui::pacing::label(&a), Some("max speed"));
    // Typing a value: r is a character, not the toggle.
    key(&mut a, KeyCode::Char('2'));
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Char('r'));
    assert!(!a.realtime);
    assert!(a.input.as_ref().is_some_and(|i| i.buffer.ends_with('r')));
}

#[test]
fn a_real_rig_refuses_the_pace_toggle() {
    let mut a = App::new(Profile::load("profiles/m6-cobotta.toml").unwrap());
    key(&mut a, KeyCode::Char('r'));
    assert!(!a.realtime && !a.control.is_realtime());
    assert!(matches!(a.status, Some(Status::Error(_))));
    assert_eq!(ffpick::tui::pacing::label(&a), None);
}

#[test]
fn the_technician_labels_a_real_rig_move_and_stop_from_the_campaign_pane() {
    use ffpick::tui::app::CountPrompt;
    let mut a = app();
    key(&mut a, KeyCode::Char('5'));
    key(&mut a, KeyCode::Char('l'));
    assert!(a.count_prompt.is_none(), "nothing to label yet");
    let dir = PathBuf::from("recordings/campaigns/real");
    handle_event(
        &mut a,
        AppEvent::CampaignStarted {
            dir: dir.clone(),
            trials: 3,
            estimation: true,
        },
    );
    // Task 2 (index 1): the first attempt was measured on a real rig (no ground truth), the
    // second did not reach the move-and-stop.
    let mut measured = tui_common::attempt([250.0, -60.0], AttemptOutcome::Held, Some((1, 1)));
    measured.true_held = None;
    let missed = tui_common::attempt([251.0, -60.0], AttemptOutcome::NoContact, None);
    handle_event(
        &mut a,
        AppEvent::CampaignTask {
            index: 1,
            outcome: Box::new(tui_common::task(12.0, 1, vec![measured, missed])),
            wall_s: 1.0,
        },
    );
    key(&mut a, KeyCode::Char('l'));
    assert_eq!(
        a.count_prompt,
        Some(CountPrompt::Attempt {
            record: dir.clone(),
            task: 1,
            attempt: 1,
        })
    );
    assert!(
        a.count_prompt
            .as_ref()
            .unwrap()
            .question()
            .starts_with("Task 1 attempt 1: how many bolts")
    );
    // 3 is not an answer (nor a pane switch while the question is open); 2 is.
    key(&mut a, KeyCode::Char('3'));
    assert_eq!(a.pane, Pane::Campaign);
    key(&mut a, KeyCode::Char('2'));
    assert!(a.count_prompt.is_none());
    assert_eq!(
        a.outbox.pop(),
        Some(Command::LabelAttempt {
            record: dir,
            task: 1,
            attempt: 1,
            count: 2,
        })
    );
    // Labelled: pressing l again does not ask for the same attempt.
    key(&mut a, KeyCode::Char('l'));
    assert!(a.count_prompt.is_none());
}

#[test]
fn a_picked_capture_question_takes_the_count_keys() {
    let mut a = app();
    key(&mut a, KeyCode::Char('3'));
    handle_event(&mut a, AppEvent::AskCount);
    key(&mut a, KeyCode::Char('2'));
    assert_eq!(a.outbox.pop(), Some(Command::PickCount(Some(2))));
    handle_event(&mut a, AppEvent::AskCount);
    key(&mut a, KeyCode::Esc);
    assert_eq!(a.outbox.pop(), Some(Command::PickCount(None)));
    assert_eq!(a.pane, Pane::Capture);
}

/// Down until `key` is selected on the Gains pane.
fn select(a: &mut App, wanted: &str) {
    key(a, KeyCode::Char('2'));
    let i = a
        .gains
        .keys
        .iter()
        .position(|t| t.key == wanted)
        .expect(wanted);
    for _ in 0..i {
        key(a, KeyCode::Down);
    }
    assert_eq!(a.selected_key(), Some(wanted));
}

#[test]
fn kyd_edited_and_saved_changes_that_value_only_comments_included() {
    let dir = tmp_dir("kyd");
    let original_path = dir.join("m6-sim.toml");
    std::fs::copy("profiles/m6-sim.toml", &original_path).unwrap();
    let original = std::fs::read_to_string(&original_path).unwrap();
    let mut a = App::new(Profile::load(&original_path).unwrap());
    select(&mut a, "control.kyd");
    let before = a.profile.control().kyd;
    let new = if before == 0.25 { 0.3 } else { 0.25 };
    type_gain(&mut a, &format!("{new}"));
    assert_eq!(a.confirm, None, "{new} is inside kyd's band: no question");
    assert_eq!(a.profile.control().kyd, new);
    assert!(
        a.messages
            .newest_first()
            .any(|m| m.text.contains("control.kyd")),
        "the change is logged"
    );
    let path = dir.join("m6-sim-tuned.toml");
    save_as(&mut a, &path);
    let saved = std::fs::read_to_string(&path).unwrap();
    let changed: Vec<(&str, &str)> = original
        .lines()
        .zip(saved.lines())
        .filter(|(o, s)| o != s)
        .collect();
    assert_eq!(saved.lines().count(), original.lines().count(), "{saved}");
    assert_eq!(changed.len(), 1, "{changed:?}");
    let (o, s) = changed[0];
    assert!(o.trim_start().starts_with("kyd"), "{o}");
    assert_eq!(
        s.replacen(&format!("{new}"), "X", 1),
        o.replacen(&format!("{before}"), "X", 1),
        "the same line but for the value"
    );
    let check = std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["check", "-q"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(check.status.success(), "ffpick check: {check:?}");
    assert_eq!(Profile::load(&path).unwrap().control().kyd, new);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn kz_of_1e9_asks_before_it_is_used() {
    let mut a = app();
    select(&mut a, "control.kz");
    let before = a.profile.gain(Gain::Kz);
    type_gain(&mut a, "1e9");
    let Some(Confirm::SoftRange {
        key: asked, value, ..
    }) = a.confirm.clone()
    else {
        panic!("no question: {:?}", a.confirm)
    };
    assert_eq!((asked.as_str(), value), ("control.kz", 1e9));
    assert!(
        a.confirm
            .as_ref()
            .unwrap()
            .question()
            .contains("far outside")
    );
    assert_eq!(
        a.profile.gain(Gain::Kz),
        before,
        "not used before the answer"
    );
    key(&mut a, KeyCode::Char('n'));
    assert_eq!(a.profile.gain(Gain::Kz), before);
    type_gain(&mut a, "1e9");
    key(&mut a, KeyCode::Char('y'));
    assert_eq!(a.profile.gain(Gain::Kz), 1e9, "the technician said yes");
}
