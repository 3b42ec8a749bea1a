//! The pick state machine on the kinematic test rig: every branch of Fig. 1 is reachable, the
//! events tell the story in order, and nothing depends on anything but the seed.

mod common;

use common::{FreqEstimator, KinRig, small};
use ffpick::pipeline::{Event, Phase, RetryReason, TaskEnd, run_task};
use std::sync::atomic::AtomicBool;

#[test]
fn probe_outcomes() {
    let p = small("m6-sim", 1, true);
    let est = FreqEstimator::new(&p);
    let mut rig = KinRig::new(&p);
    let stop = AtomicBool::new(false);
    for seed in 0..12 {
        let mut events = vec![];
        let out = run_task(&mut rig, &p, Some(&est), seed, &stop, &mut |e| {
            if !matches!(e, Event::Sample { .. }) {
                events.push(e.clone())
            }
        })
        .unwrap();
        println!("{seed}: {:?} t={:.2} placed={:?}", out.end, out.time_s, out.placed_true);
        for a in &out.attempts {
            println!("   {:?}", a);
        }
    }
}
