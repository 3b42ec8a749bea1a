//! A first run on the virtual COBOTTA (sim backing, real time): a dry run at 20 % and a step run
//! each finish one pick, and every set-point either sends stays inside the workspace box and
//! under the mode's speed limit per 8 ms slave cycle.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, cobotta_profile, serve, slack_guarded};
use ffpick::hw::virtual_cobotta::{Options, VirtualCobotta};
use ffpick::pipeline::{Event, Phase, TaskEnd, run_task};
use ffpick::profile::Profile;
use ffpick::rig::Rig;
use ffpick::rigs::first_run::{self, StepGate, StepKey, Stepped};
use ffpick::safety::Limits;
use ffpick::sim::SimRig;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// One attempt per task, 5-DoF only, a small pile.
fn one_pick(p: &Profile) -> Profile {
    p.edited(|r| {
        r.campaign.estimation = false;
        r.campaign.max_attempts = 1;
        r.rig.sim.as_mut().unwrap().bolts = 20;
    })
    .unwrap()
}

/// Every slvMove target inside the box, and no step between two longer than `max_speed` allows
/// in one 8 ms slave cycle.
fn assert_inside_limits(server: &VirtualCobotta, p: &Profile) {
    let lim = Limits::from_profile(p);
    let targets = server.slave_targets();
    assert!(targets.len() > 100, "{} targets", targets.len());
    let cycle_mm = p.safety().max_speed_mm_s * 0.008;
    for w in targets.windows(2) {
        lim.check_target(&w[1]).unwrap();
        let step = w[0].step_mm(&w[1]);
        assert!(
            step <= cycle_mm + 1e-6,
            "{step:.3} mm in one slave cycle (limit {cycle_mm:.3})"
        );
    }
}

fn end_ok(end: &TaskEnd) {
    assert!(
        matches!(end, TaskEnd::Placed | TaskEnd::AttemptsExhausted),
        "{end:?}"
    );
}

#[test]
fn a_dry_run_at_20_percent_finishes_a_pick_inside_the_limits() {
    let base = one_pick(&cobotta_profile());
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, served) = serve(&base, sim, Options::default(), |_| {});
    let dry = first_run::dry_run(&served, 20.0).unwrap();
    let mut rig = slack_guarded(&dry, SLACK_WATCHDOG_MS);
    let stop = AtomicBool::new(false);
    let out = run_task(&mut rig, &dry, None, 3, &stop, &mut |_| {}).unwrap();
    eprintln!(
        "dry run: {:?} in {:.1} s, {} attempt(s)",
        out.end,
        out.time_s,
        out.attempts.len()
    );
    end_ok(&out.end);
    assert!(!out.attempts.is_empty());
    // 20 % of the 250 mm/s limit: 0.4 mm a slave cycle.
    assert_inside_limits(&server, &dry);
    rig.shutdown().unwrap();
}

#[test]
fn a_step_run_stops_before_each_phase_and_finishes_a_pick() {
    let base = one_pick(&cobotta_profile());
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, served) = serve(&base, sim, Options::default(), |_| {});
    let (tx, rx) = std::sync::mpsc::channel();
    let stops = Arc::new(Mutex::new(Vec::new()));
    let gate = {
        let (stops, tx) = (stops.clone(), tx.clone());
        // The operator presses Enter at every stop.
        StepGate::new(&served, rx, move |s: &first_run::StepStop| {
            stops.lock().unwrap().push((s.phase, s.next.clone()));
            tx.send(StepKey::Next).unwrap();
        })
    };
    let mut rig = Stepped::new(slack_guarded(&served, SLACK_WATCHDOG_MS), gate.clone());
    let stop = AtomicBool::new(false);
    let entered = Arc::new(Mutex::new(Vec::new()));
    let out = {
        let entered = entered.clone();
        run_task(&mut rig, &served, None, 3, &stop, &mut move |e: &Event| {
            if let Event::PhaseEntered { phase, .. } = e {
                entered.lock().unwrap().push(*phase);
            }
            gate.observe(e)
        })
        .unwrap()
    };
    end_ok(&out.end);
    let stops = stops.lock().unwrap().clone();
    eprintln!("{stops:#?}");
    let phases: Vec<Phase> = stops.iter().map(|s| s.0).collect();
    // Every phase the pick entered was stopped before, in order.
    assert_eq!(phases, *entered.lock().unwrap());
    assert!(
        phases.starts_with(&[Phase::Approach, Phase::Descent]),
        "{phases:?}"
    );
    assert!(
        stops[0]
            .1
            .starts_with("open the jaws, move to the start point"),
        "{stops:?}"
    );
    assert_inside_limits(&server, &served);
    rig.inner.shutdown().unwrap();
    drop(tx);
}

#[test]
fn an_air_run_picks_without_ever_closing_the_jaws_inside_the_limits() {
    let base = one_pick(&cobotta_profile());
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, served) = serve(&base, sim, Options::default(), |_| {});
    let mut rig = first_run::Air::new(slack_guarded(&served, SLACK_WATCHDOG_MS));
    let stop = AtomicBool::new(false);
    let out = run_task(&mut rig, &served, None, 3, &stop, &mut |_| {}).unwrap();
    end_ok(&out.end);
    assert!(rig.skipped >= 1, "the pick closed {} times", rig.skipped);
    let log = server.log();
    assert!(
        log.iter().any(|l| l.contains("HandMoveA")),
        "the jaws opened"
    );
    assert!(
        !log.iter().any(|l| l.contains("HandMoveH")),
        "a close reached the controller"
    );
    assert_eq!(
        server
            .with_rig(|r| r.ground_truth())
            .flatten()
            .map(|g| g.held),
        Some(0)
    );
    assert_inside_limits(&server, &served);
    rig.shutdown().unwrap();
}
