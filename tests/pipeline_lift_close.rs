//! The check lift on the pile test rig: slow only while it draws the bolt out of the pile.

mod common;

use common::pile_rig::{PileRig, small_campaign};
use ffpick::pipeline::{AttemptOutcome, Event, Phase, run_task};
use ffpick::profile::Profile;
use std::sync::atomic::AtomicBool;

/// Per attempt: its outcome and the seconds it spent in the Lift phase.
fn lift_seconds(p: &Profile, seed: u64) -> Vec<(Option<AttemptOutcome>, f64)> {
    let mut rig = PileRig::new(p);
    let mut events = vec![];
    let out = run_task(&mut rig, p, None, seed, &AtomicBool::new(false), &mut |e| {
        events.push(e.clone())
    })
    .unwrap();
    let entered: Vec<(u32, Phase, f64)> = events
        .iter()
        .filter_map(|e| match e {
            Event::PhaseEntered { attempt, phase, t } => Some((*attempt, *phase, *t)),
            _ => None,
        })
        .collect();
    // Attempts count from 1; a phase lasts until the next one begins (or the task ends).
    let time_in = |attempt: u32, phase: Phase| -> f64 {
        entered
            .iter()
            .enumerate()
            .filter(|(_, (a, ph, _))| *a == attempt && *ph == phase)
            .map(|(i, (_, _, t0))| entered.get(i + 1).map_or(out.time_s, |e| e.2) - t0)
            .sum()
    };
    (1..)
        .zip(&out.attempts)
        .map(|(n, a)| (a.outcome, time_in(n, Phase::Lift)))
        .collect()
}

#[test]
fn only_the_first_part_of_the_check_lift_is_slow() {
    let all_slow = small_campaign("m6-sim", 1, false);
    let part = all_slow
        .edited(|r| r.grasp.check_lift_slow_mm = Some(5.0))
        .unwrap();
    let g = all_slow.grasp();
    assert!(g.lift_speed_mm_s > 2.0 * g.check_lift_speed_mm_s);
    let saved = (g.check_lift_mm - 5.0) * (1.0 / g.check_lift_speed_mm_s - 1.0 / g.lift_speed_mm_s);
    let mut lifted = 0;
    for seed in 0..6 {
        let (a, b) = (lift_seconds(&all_slow, seed), lift_seconds(&part, seed));
        // Both runs are the same up to the first lift, which the speeds alone change.
        let Some(i) = a.iter().position(|x| x.1 > 0.0) else {
            continue;
        };
        let ((o, lift_slow), (o2, lift_part)) = (a[i], b[i]);
        assert_eq!(o, o2, "seed {seed}");
        lifted += 1;
        // One more stop and start at the move's acceleration costs a few samples.
        let got = lift_slow - lift_part;
        assert!(
            (got - saved).abs() < 0.06,
            "seed {seed}: saved {got:.3} s, not {saved:.3}"
        );
    }
    assert!(lifted > 0, "no attempt reached the lift");
}
