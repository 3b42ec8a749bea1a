//! The cell's safety keys: `h` halts now from any pane and through a question, without waiting
//! for the worker; a rig job that ends in an error offers a retract before anything else moves.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::app::motion::{Jog, JogAxis};
use ffpick::app::teach::Step;
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::Arm;
use ffpick::rigs::kinematic::KinematicRig;
use ffpick::safety::Guarded;
use ffpick::tui::app::Confirm;
use ffpick::tui::cell;
use ffpick::tui::cell_state::{CellCommand, CellDone, taught_path};
use ffpick::tui::event::{AppEvent, Job};
use ffpick::tui::{App, Command, Pane, handle_event};

fn key(app: &mut App, code: KeyCode) {
    handle_event(app, AppEvent::Key(KeyEvent::new(code, KeyModifiers::NONE)));
}

#[test]
fn h_halts_now_from_every_pane_and_through_a_question() {
    let mut a = App::new(Profile::load("profiles/m6-sim.toml").unwrap());
    let flag = a.control.halt_flag().clone();
    for (i, p) in Pane::ALL.iter().enumerate() {
        a.pane = *p;
        key(&mut a, KeyCode::Char('h'));
        assert_eq!(flag.count(), i as u64 + 1, "{p:?}");
    }
    a.confirm = Some(Confirm::QuitWhileBusy);
    key(&mut a, KeyCode::Char('h'));
    assert_eq!(flag.count(), Pane::ALL.len() as u64 + 1);
    // The halt goes to the rig's own flag, not through the worker's queue.
    assert!(a.outbox.is_empty(), "{:?}", a.outbox);
    assert!(a.control.is_stopped());
}

#[test]
fn a_failed_pick_offers_a_retract_and_yes_sends_it() {
    let mut a = App::new(Profile::load("profiles/m6-sim.toml").unwrap());
    handle_event(
        &mut a,
        AppEvent::JobEnded {
            job: Job::Try,
            error: Some("robot: halted by the operator (halt now)".into()),
        },
    );
    assert_eq!(a.confirm, Some(Confirm::Retract));
    key(&mut a, KeyCode::Char('y'));
    assert_eq!(a.outbox, vec![Command::Cell(CellCommand::Retract)]);
    // R retracts at any time the rig is idle.
    a.outbox.clear();
    key(&mut a, KeyCode::Char('R'));
    assert_eq!(a.outbox, vec![Command::Cell(CellCommand::Retract)]);
}

#[test]
fn the_cell_overlay_jogs_records_and_writes_through_the_worker() {
    let mut a = App::new(Profile::load("profiles/m6-cobotta.toml").unwrap());
    key(&mut a, KeyCode::Char('a'));
    assert!(a.cell.open);
    key(&mut a, KeyCode::Right);
    let jog = |axis, amount| Command::Cell(CellCommand::Jog(Jog { axis, amount }));
    assert_eq!(a.outbox, vec![jog(JogAxis::X, 0.1)]);
    // Busy until the worker answers: a second key is refused, not queued.
    key(&mut a, KeyCode::Left);
    assert_eq!(a.outbox.len(), 1);
    handle_event(
        &mut a,
        AppEvent::Cell(CellDone::Moved(Pose::at(250.1, -60.0, 85.0))),
    );
    a.outbox.clear();
    key(&mut a, KeyCode::Char('s'));
    key(&mut a, KeyCode::Char('s'));
    key(&mut a, KeyCode::PageDown);
    assert_eq!(a.outbox, vec![jog(JogAxis::Z, -10.0)]);
    handle_event(
        &mut a,
        AppEvent::Cell(CellDone::Moved(Pose::at(250.1, -60.0, 75.0))),
    );
    a.outbox.clear();
    key(&mut a, KeyCode::Char(']'));
    assert_eq!(a.outbox, vec![jog(JogAxis::Rz, 5.0)]);
    handle_event(
        &mut a,
        AppEvent::Cell(CellDone::Moved(Pose::at(250.1, -60.0, 75.0))),
    );
    a.outbox.clear();
    // Teach home: eight times n from corner1, then Enter.
    for _ in 0..8 {
        key(&mut a, KeyCode::Char('n'));
    }
    key(&mut a, KeyCode::Enter);
    assert_eq!(
        a.outbox,
        vec![Command::Cell(CellCommand::Record(Step::Home))]
    );
    let home = Pose::at(230.0, 0.0, 120.0);
    handle_event(&mut a, AppEvent::Cell(CellDone::Recorded(Step::Home, home)));
    assert_eq!(a.cell.points.get(Step::Home), Some(home));
    a.outbox.clear();
    key(&mut a, KeyCode::Char('w'));
    assert!(
        matches!(&a.outbox[..], [Command::Cell(CellCommand::Propose(p))] if p.get(Step::Home) == Some(home))
    );
    // The worker's side, on a kinematic arm: the proposal carries the taught home.
    let p = a.profile.clone();
    let mut rig = Guarded::new(KinematicRig::new(&p, home), &p);
    let Command::Cell(cmd) = a.outbox.pop().unwrap() else {
        unreachable!()
    };
    let done = cell::run(&mut rig, &p, cmd).unwrap();
    let CellDone::Proposal { diff, .. } = &done else {
        panic!("{done:?}")
    };
    assert!(
        diff.contains("home_mm = [230.0, 0.0, 120.0]  # taught"),
        "{diff}"
    );
    handle_event(&mut a, AppEvent::Cell(done));
    key(&mut a, KeyCode::Char('w'));
    let out = taught_path(&p.source);
    assert_eq!(a.confirm, Some(Confirm::WriteTaught(out.clone())));
    key(&mut a, KeyCode::Char('y'));
    assert!(
        matches!(&a.outbox[..], [Command::Cell(CellCommand::Write { out: o, text })] if *o == out && text.contains("home_rz_deg"))
    );
    // A jog through the worker's side moves the arm by the step.
    let m = cell::run(
        &mut rig,
        &p,
        CellCommand::Jog(Jog {
            axis: JogAxis::Z,
            amount: -1.0,
        }),
    )
    .unwrap();
    assert!(
        matches!(m, CellDone::Moved(q) if (q.z - 119.0).abs() < 0.06),
        "{m:?}"
    );
    assert!((rig.pose().z - 119.0).abs() < 0.06);
}

#[test]
fn the_cell_overlay_draws_the_hand_the_points_and_the_diff() {
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    let mut a = App::new(Profile::load("profiles/m6-cobotta.toml").unwrap());
    a.live.pose = Some(Pose::at(250.0, -45.0, 10.0));
    a.cell.open = true;
    a.cell
        .points
        .set(Step::Corner1, Pose::at(212.4, -80.71, 35.0));
    a.cell.proposal = Some((
        String::new(),
        "-     yaw_deg = 0.0\n+ 131 yaw_deg = 4.0  # taught 2026-12-24\n".into(),
    ));
    let mut t = Terminal::new(TestBackend::new(120, 40)).unwrap();
    t.draw(|f| ffpick::tui::ui::draw(f, &a)).unwrap();
    insta::assert_snapshot!("cell_overlay_120x40", t.backend());
}
