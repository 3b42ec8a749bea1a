//! Quasi-static signs: the sim's readings have the signs Eqs. 1–5 need, so positive gains move
//! the hand to shrink the deformation. Fingertips pressed on the flat floor of the empty output
//! bin (friction holds the tip ends while the hand is nudged).

use crate::common::*;
use ffpick::control::{feedback, raw_correction};
use ffpick::profile::ControlSection;

/// Eq. 3 alone settled: |d1 + d2 − d_ref| inside `converge_tol_mm` for `converge_cycles` cycles
/// (these tests run the D_z descent without the other four feedbacks).
#[derive(Default)]
struct DzSettled {
    run: u32,
}

impl DzSettled {
    fn update(&mut self, s: &Sample, k: &ControlSection) -> bool {
        let sum = s.fingers[0].d + s.fingers[1].d;
        self.run = if (sum - k.d_ref_mm).abs() <= k.converge_tol_mm {
            self.run + 1
        } else {
            0
        };
        self.run >= k.converge_cycles
    }
}
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Rig, SensorStream};
use ffpick::sensor::Sample;
use ffpick::sim::SimRig;

/// Mean of the last `n` of `k` samples after servoing to `pose`.
fn settle_at(rig: &mut SimRig, pose: Pose, k: usize, n: usize) -> Sample {
    rig.servo(pose).unwrap();
    let mut acc = [0.0; 6];
    for i in 0..k {
        let s = rig.next_sample().unwrap();
        if i >= k - n {
            for (a, c) in acc.iter_mut().zip(s.channels()) {
                *a += c / n as f64;
            }
        }
    }
    let r = |t1, t2, d| ffpick::sensor::FingerReading { t1, t2, d };
    Sample {
        fingers: [r(acc[0], acc[2], acc[4]), r(acc[1], acc[3], acc[5])],
        ..Sample::default()
    }
}

/// Descend onto the output bin floor with Eq. 3 only; returns the rig and the pose where
/// d1 + d2 converged on d_ref.
fn pressed_on_floor(p: &Profile) -> (SimRig, Pose) {
    let mut rig = SimRig::new(p).expect("rig");
    rig.begin_task(1).unwrap();
    let out = &p.rig().output_bin;
    let start = Pose::at(out.center_mm[0], out.center_mm[1], out.center_mm[2] + 10.0);
    // Up out of the source bin, across, down; let it arrive and stop ringing.
    let here = rig.pose();
    settle_at(&mut rig, Pose { z: 80.0, ..here }, 100, 1);
    settle_at(&mut rig, Pose { z: 80.0, ..start }, 150, 1);
    settle_at(&mut rig, start, 150, 1);
    let mut k = p.control().clone();
    (k.kx, k.ky, k.krx, k.krz) = (0.0, 0.0, 0.0, 0.0);
    let mut conv = DzSettled::default();
    let mut target = start;
    for _ in 0..2000 {
        let s = rig.next_sample().unwrap();
        if conv.update(&s, &k) {
            return (rig, target);
        }
        target = feedback(&s, &k, p.period_s()).apply(&target);
        rig.servo(target).unwrap();
    }
    panic!("the Dz descent never converged; at {target}");
}

#[test]
fn a_dz_descent_stops_on_the_surface_at_d_ref() {
    let p = small("m6-sim", 4);
    let (rig, at) = pressed_on_floor(&p);
    let floor = p.rig().output_bin.center_mm[2];
    // Fingertip ends just at the floor: pressed ≈ (d_ref − 2·rest)/2 into the sheet, no deeper.
    let press = (p.control().d_ref_mm - 2.0 * p.sensor().depression_rest_mm) / 2.0;
    assert!(
        (at.z - (floor - press)).abs() < 0.3,
        "stopped at z {:.3}, expected ≈ {:.3}",
        at.z,
        floor - press
    );
    assert!(
        rig.pose().z > floor - 1.0,
        "crashed into the floor: {}",
        rig.pose()
    );
}

#[test]
fn nudges_read_with_the_signs_the_equations_need() {
    let p = small("m6-sim", 4);
    let (mut rig, at) = pressed_on_floor(&p);
    let k = p.control();
    let base = settle_at(&mut rig, at, 60, 20);
    // Hand +x: the tip ends stick, the tips swing toward −x: t2 < 0, Eq. 1 moves the hand back.
    let s = settle_at(&mut rig, at.translated_local(0.4, 0.0, 0.0), 60, 20);
    let [f1, f2] = s.fingers;
    assert!(
        f1.t2 < base.fingers[0].t2 - 0.3 && f2.t2 < base.fingers[1].t2 - 0.3,
        "{s:?}"
    );
    assert!(raw_correction(&s, k).dx < 0.0);
    settle_at(&mut rig, at, 60, 1);
    // Hand +y: t1 < 0 on both, Eq. 2 moves the hand back.
    let s = settle_at(&mut rig, at.translated_local(0.0, 0.15, 0.0), 60, 20);
    assert!(
        s.fingers[0].t1 < base.fingers[0].t1 - 0.1 && s.fingers[1].t1 < base.fingers[1].t1 - 0.1,
        "{s:?} vs {base:?}"
    );
    assert!(raw_correction(&s, k).dy < 0.0);
    settle_at(&mut rig, at, 60, 1);
    // Hand 0.3 mm lower: both d rise, Eq. 3 lifts the hand.
    let s = settle_at(&mut rig, at.translated_local(0.0, 0.0, -0.3), 60, 20);
    assert!(s.fingers[0].d > base.fingers[0].d + 0.1 && s.fingers[1].d > base.fingers[1].d + 0.1);
    assert!(raw_correction(&s, k).dz > 0.0);
    settle_at(&mut rig, at, 60, 1);
    // Roll +1° about hand x lifts finger 1: d1 < d2, Eq. 4 rolls back.
    let s = settle_at(&mut rig, at.rotated_local(1.0, 0.0), 60, 20);
    assert!(s.fingers[0].d < s.fingers[1].d - 0.05, "{s:?}");
    assert!(raw_correction(&s, k).rx < 0.0);
    settle_at(&mut rig, at, 60, 1);
    // Eq. 5's rz (finger 1 toward +x, about hand −z): the tip ends stick, so t21 < t22 and
    // Eq. 5 turns back.
    let c = ffpick::control::Correction {
        rz: 1.0,
        ..Default::default()
    };
    let s = settle_at(&mut rig, c.apply(&at), 60, 20);
    assert!(s.fingers[0].t2 < s.fingers[1].t2 - 0.2, "{s:?}");
    assert!(raw_correction(&s, k).rz < 0.0);
}

#[test]
fn the_full_feedback_undoes_a_sideways_nudge() {
    let p = small("m6-sim", 4);
    let (mut rig, at) = pressed_on_floor(&p);
    let nudged = at.translated_local(0.4, 0.15, 0.0);
    let s0 = settle_at(&mut rig, nudged, 60, 1);
    let load = |s: &Sample| {
        let [a, b] = s.fingers;
        (a.t2 + b.t2).abs() + (a.t1 + b.t1).abs()
    };
    let mut target = nudged;
    let mut last = s0;
    for _ in 0..300 {
        last = rig.next_sample().unwrap();
        target = feedback(&last, p.control(), p.period_s()).apply(&target);
        rig.servo(target).unwrap();
    }
    assert!(
        load(&last) < 0.5 * load(&s0),
        "deformation {:.2} -> {:.2}",
        load(&s0),
        load(&last)
    );
}

#[test]
fn a_dz_descent_into_the_pile_stops_on_top_of_it() {
    let p = profile("m6-sim");
    let mut k = p.control().clone();
    (k.kx, k.ky, k.krx, k.krz) = (0.0, 0.0, 0.0, 0.0);
    let floor = p.rig().bin.center_mm[2];
    for task in 1..=3 {
        let mut rig = SimRig::new(&p).expect("rig");
        rig.begin_task(task).unwrap();
        let mut target = rig.pose();
        let mut conv = DzSettled::default();
        let mut done = false;
        for _ in 0..2000 {
            let s = rig.next_sample().unwrap();
            if conv.update(&s, &k) {
                done = true;
                break;
            }
            target = feedback(&s, &k, p.period_s()).apply(&target);
            rig.servo(target).unwrap();
        }
        assert!(done, "task {task}: no convergence, at {target}");
        // The pile is 2–3 bolts deep: the tips rest on bolts well above the floor.
        assert!(target.z > floor + 3.0, "task {task}: stopped at {target}");
        let lowest = rig
            .bolt_positions()
            .iter()
            .map(|b| b[2])
            .fold(f64::MAX, f64::min);
        assert!(
            lowest > floor,
            "task {task}: a bolt was pushed into the floor ({lowest})"
        );
    }
}
