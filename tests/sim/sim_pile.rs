//! The pile: 60 bolts settle and stay in the bin; the same profile and seed give bit-identical
//! sensor streams, on any thread, after any other task.

use crate::common::*;
use ffpick::control::feedback;
use ffpick::rig::{Arm, GraspPose, Gripper, Rig, SensorStream};
use ffpick::sim::SimRig;

#[test]
fn a_pile_of_60_settles_and_stays_in_the_bin() {
    let p = profile("m6-sim");
    assert_eq!(p.rig().sim.as_ref().unwrap().bolts, 60);
    let mut rig = SimRig::new(&p).expect("rig");
    let stats = rig.settle_stats();
    assert!(stats.converged, "{stats:?}");
    assert!(stats.max_speed_mm_s < 3.0, "{stats:?}");
    assert_eq!(stats.outside_bin, 0, "{stats:?}");
    let before = rig.bolt_positions();
    // Another second with the hand above the bin: nothing creeps, nothing leaves.
    for _ in 0..200 {
        rig.next_sample().unwrap();
    }
    let after = rig.bolt_positions();
    let moved = before
        .iter()
        .zip(&after)
        .map(|(a, b)| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    assert!(moved < 0.2, "a resting bolt moved {moved:.3} mm");
    let truth = rig.ground_truth().unwrap();
    assert_eq!((truth.held, truth.in_output_bin, truth.lost), (0, 0, 0));
}

/// FNV-1a over every sample's bits.
fn hash_samples(samples: &[ffpick::sensor::Sample]) -> u64 {
    let mut bytes = Vec::new();
    for s in samples {
        bytes.extend(s.seq.to_le_bytes());
        bytes.extend(s.t.to_bits().to_le_bytes());
        for c in s.channels() {
            bytes.extend(c.to_bits().to_le_bytes());
        }
        bytes.push(s.saturated);
    }
    ffpick::hashing::fnv1a(&bytes)
}

/// A task that touches the pile: a descent with the paper's feedback into the bin, then a
/// close and a lift; returns the hash of every sample.
fn descend_and_lift(task: u64) -> u64 {
    let p = small("m6-sim", 20);
    let mut rig = SimRig::new(&p).expect("rig");
    rig.begin_task(task).expect("task");
    let mut samples = Vec::new();
    let period = p.period_s();
    let mut target = rig.pose();
    for _ in 0..400 {
        let s = rig.next_sample().unwrap();
        samples.push(s);
        target = feedback(&s, p.control(), period).apply(&target);
        rig.servo(target).unwrap();
    }
    rig.grip(p.grasp().close_force_n, p.grasp().close_speed_mm_s)
        .unwrap();
    for _ in 0..100 {
        samples.push(rig.next_sample().unwrap());
    }
    rig.servo(target.translated_local(0.0, 0.0, 40.0)).unwrap();
    for _ in 0..100 {
        samples.push(rig.next_sample().unwrap());
    }
    hash_samples(&samples)
}

fn staged(task: u64) -> u64 {
    let p = small("m6-sim", 20);
    let (trace, _) = staged_movestop(&p, 1, GraspPose::ShaftHorizontal, task);
    let mut bytes = Vec::new();
    for r in &trace.rows {
        for c in r {
            bytes.extend(c.to_bits().to_le_bytes());
        }
    }
    ffpick::hashing::fnv1a(&bytes)
}

#[test]
fn two_runs_give_bit_identical_sensor_streams() {
    let a = descend_and_lift(7);
    // Another task in between, and the repeat on another thread.
    let _ = descend_and_lift(8);
    let b = std::thread::spawn(|| descend_and_lift(7)).join().unwrap();
    assert_eq!(a, b, "descent streams differ");
    assert_ne!(a, descend_and_lift(9), "the task seed changes nothing");
    let s1 = staged(2);
    let s2 = std::thread::spawn(|| staged(2)).join().unwrap();
    assert_eq!(s1, s2, "staged move-and-stop streams differ");
}
