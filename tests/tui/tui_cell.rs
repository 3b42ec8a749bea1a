//! The cell's safety keys: `h` halts now from any pane and through a question, without waiting
//! for the worker; a rig job that ends in an error offers a retract before anything else moves.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ffpick::profile::Profile;
use ffpick::tui::app::Confirm;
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
    assert_eq!(a.outbox, vec![Command::Retract]);
    // R retracts at any time the rig is idle.
    a.outbox.clear();
    key(&mut a, KeyCode::Char('R'));
    assert_eq!(a.outbox, vec![Command::Retract]);
}
