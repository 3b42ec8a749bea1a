//! The pick state machine on the pile test rig (`common::pile_rig`): the branches of Fig. 1, the
//! events in order, the bounds (attempts, time budget, stop, rig faults), and decisions that
//! never read the truth.

use crate::common;

use crate::common::pile_rig::{FreqEstimator, PileRig, run_recorded as run, small_campaign};
use ffpick::counting::CountEstimator;
use ffpick::pipeline::{Event, Phase, PipelineError, RetryReason, TaskEnd, run_task};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Gripper, GroundTruth, Rig, RigError, SensorStream};
use ffpick::sensor::Sample;
use std::sync::atomic::AtomicBool;

fn phases_of_last_attempt(events: &[Event]) -> Vec<Phase> {
    let last = events
        .iter()
        .filter_map(|e| match e {
            Event::AttemptStarted { attempt, .. } => Some(*attempt),
            _ => None,
        })
        .max()
        .unwrap();
    events
        .iter()
        .filter_map(|e| match e {
            Event::PhaseEntered { attempt, phase, .. } if *attempt == last => Some(*phase),
            _ => None,
        })
        .collect()
}

#[test]
fn a_placed_task_runs_fig1_in_order_and_times_add_up() {
    let p = small_campaign("m6-sim", 1, true);
    let mut rig = PileRig::new(&p);
    let mut seen_retry = [false; 2];
    let mut placed = 0;
    for seed in 0..12 {
        let (out, ev) = run(&mut rig, &p, seed);
        assert!(matches!(ev.first(), Some(Event::TaskStarted { .. })));
        assert!(matches!(ev.last(), Some(Event::TaskFinished { .. })));
        assert!(out.attempts.len() as u32 <= p.campaign().max_attempts);
        // Task time is rig time, all of it inside some phase.
        assert!(
            (out.phase_times.total() - out.time_s).abs() < 1e-6,
            "{out:?}"
        );
        let samples = ev
            .iter()
            .filter(|e| matches!(e, Event::Sample { .. }))
            .count();
        let expect = (out.time_s / p.period_s()).round() as usize / 10;
        assert!(samples.abs_diff(expect) <= 1, "{samples} vs {expect}");
        for a in &out.attempts {
            match a.retry {
                Some(RetryReason::NotGrasped) => seen_retry[0] = true,
                Some(RetryReason::CountNotOne) => seen_retry[1] = true,
                _ => {}
            }
            // An estimate is only made for a detected grasp.
            assert!(a.estimate.is_none() || a.grasped);
        }
        if out.end == TaskEnd::Placed {
            placed += 1;
            use Phase::*;
            assert_eq!(
                phases_of_last_attempt(&ev),
                [
                    Approach, Descent, Feedback, Close, Lift, MoveStop, Transport, Place
                ]
            );
            let last = out.attempts.last().unwrap();
            assert_eq!(last.estimate.unwrap().count, 1);
            // What the jaws closed on is recorded where check 1 was read.
            let w = last.grip_width_mm.expect("check 1 was read");
            assert!(w > 0.5 && w < p.grasp().open_width_mm, "grip width {w}");
            // The order of the checks and the estimate within the last attempt.
            let tail: Vec<&Event> = ev
                .iter()
                .rev()
                .take_while(|e| !matches!(e, Event::AttemptStarted { .. }))
                .filter(|e| matches!(e, Event::GraspCheck { .. } | Event::Estimate { .. }))
                .collect();
            assert!(matches!(
                tail[..],
                [
                    Event::GraspCheck { which: 4, .. },
                    Event::Estimate { .. },
                    Event::GraspCheck { which: 3, .. },
                    Event::GraspCheck { which: 2, .. },
                    Event::GraspCheck { which: 1, .. }
                ]
            ));
        }
    }
    assert!(placed >= 3, "placed {placed}");
    assert_eq!(
        seen_retry,
        [true, true],
        "both retry branches are exercised"
    );
}

#[test]
fn five_dof_only_never_moves_and_stops() {
    let p = small_campaign("m6-sim", 1, false);
    let mut rig = PileRig::new(&p);
    let mut outcomes = vec![];
    for seed in 0..8 {
        let (out, ev) = run(&mut rig, &p, seed);
        assert!(!ev.iter().any(|e| matches!(
            e,
            Event::PhaseEntered {
                phase: Phase::MoveStop,
                ..
            } | Event::Estimate { .. }
        )));
        assert_eq!(out.phase_times.move_stop, 0.0);
        for a in &out.attempts {
            // Placed as soon as a grasp is detected.
            assert_eq!(a.retry.is_none(), a.grasped, "{a:?}");
        }
        outcomes.push(out);
    }
    // Without estimation, multiples get placed too.
    assert!(outcomes.iter().any(|o| o.placed_true == Some(1)));
    assert!(outcomes.iter().any(|o| o.placed_true.unwrap_or(0) >= 2));
}

#[test]
fn tasks_are_independent_of_what_ran_before() {
    let p = small_campaign("m6-sim", 1, true);
    let mut used = PileRig::new(&p);
    for seed in 0..3 {
        run(&mut used, &p, seed);
    }
    let (a, _) = run(&mut used, &p, 7);
    let (b, _) = run(&mut PileRig::new(&p), &p, 7);
    assert_eq!(a, b);
}

/// A rig whose ground truth is nonsense: the decisions must not change.
struct Liar(PileRig, u32);

impl SensorStream for Liar {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.1 = self.1.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        self.0.next_sample()
    }
    ffpick::forward_rig!(self.0 => link_health);
}
impl Arm for Liar {
    ffpick::forward_rig!(self.0 => Arm);
}
impl Gripper for Liar {
    ffpick::forward_rig!(self.0 => Gripper);
}
impl Rig for Liar {
    fn describe(&self) -> String {
        "liar".into()
    }
    ffpick::forward_rig!(self.0 => begin_task, stage_grasp, shutdown);
    fn ground_truth(&self) -> Option<GroundTruth> {
        Some(GroundTruth {
            held: self.1 % 4,
            in_output_bin: self.1 % 7,
            lost: 0,
        })
    }
}

#[test]
fn decisions_never_read_the_ground_truth() {
    let p = small_campaign("m6-sim", 1, true);
    for seed in 0..4 {
        let (mut honest, _) = run(&mut PileRig::new(&p), &p, seed);
        let (mut lied, _) = run(&mut Liar(PileRig::new(&p), 1), &p, seed);
        for o in [&mut honest, &mut lied] {
            o.placed_true = None;
            for a in &mut o.attempts {
                // Scoring fields: copied from the truth, never read by a decision.
                a.true_held = None;
                a.held_after_lift = None;
            }
        }
        assert_eq!(honest, lied);
    }
}

#[test]
fn attempts_budget_stop_and_faults_bound_a_task() {
    // Budget: a task that cannot finish in 4 s of rig time ends there.
    let p = small_campaign("m6-sim", 1, true)
        .edited(|r| r.campaign.task_budget_s = 4.0)
        .unwrap();
    let (out, _) = run(&mut PileRig::new(&p), &p, 1);
    assert_eq!(out.end, TaskEnd::BudgetExceeded);
    assert!(
        out.time_s <= 4.0 + p.period_s() + 1e-9 && out.time_s > 3.9,
        "{}",
        out.time_s
    );

    // Attempts: one attempt only, never more.
    let p1 = small_campaign("m6-sim", 1, true)
        .edited(|r| r.campaign.max_attempts = 1)
        .unwrap();
    for seed in 0..6 {
        let (out, _) = run(&mut PileRig::new(&p1), &p1, seed);
        assert_eq!(out.attempts.len(), 1);
        if out.attempts[0].retry.is_some() {
            assert_eq!(out.end, TaskEnd::AttemptsExhausted);
        }
    }

    // Stop: a raised flag ends the task at the next sample, unrecorded.
    let p = small_campaign("m6-sim", 1, true);
    let est = FreqEstimator::new(&p);
    let stop = AtomicBool::new(true);
    let r = run_task(&mut PileRig::new(&p), &p, Some(&est), 1, &stop, &mut |_| {});
    assert_eq!(r, Err(PipelineError::Stopped));

    // Estimation asked for but no estimator: refused up front.
    let r = run_task(
        &mut PileRig::new(&p),
        &p,
        None,
        1,
        &AtomicBool::new(false),
        &mut |_| {},
    );
    assert_eq!(r, Err(PipelineError::NoEstimator));

    // A refused command ends the task as a rig fault.
    let mut rig = PileRig::new(&p);
    rig.fail_after = Some(300);
    let (out, _) = run(&mut rig, &p, 1);
    assert!(
        matches!(out.end, TaskEnd::RigFault(ref m) if m.contains("test fault")),
        "{:?}",
        out.end
    );
}

#[test]
fn a_one_finger_start_ends_with_both_sheets_loaded() {
    let p = small_campaign("m6-sim", 1, false);
    let mut rig = PileRig::new(&p);
    let bin = p.rig().bin.clone();
    let start = |seed: u64| {
        let mut r = ffpick::rng::Rng::new(seed);
        Some(Pose::at(
            bin.center_mm[0] + r.range(-25.0, 25.0),
            bin.center_mm[1] + r.range(-15.0, 15.0),
            bin.center_mm[2] + p.control().approach_height_mm,
        ))
    };
    let found = common::seating::one_finger_starts(&mut rig, &p, 1..=200, 3, &start);
    assert_eq!(
        found.len(),
        3,
        "three one-finger starts among 200 seeded starts"
    );
    for r in found {
        assert!(
            r.seated && r.end.loaded == [true, true],
            "start {}: still {:?} after the 5-DoF feedback (d {:.2} / {:.2}) at {}",
            r.seed,
            r.end.loaded,
            r.last.fingers[0].d,
            r.last.fingers[1].d,
            r.pose
        );
    }
}

/// A pile whose friction holds empty jaws 2 mm apart until the tips are 3 mm above where the
/// close began; nothing is ever caught. Records each grip's start z and the highest set-point z
/// until the jaws reopen.
struct FrictionHeldJaws {
    rig: PileRig,
    open_width: f64,
    grip_z: Option<f64>,
    lifts: Vec<(f64, f64)>,
    /// Every width the jaws were opened to, with the set-point z at the time.
    opened: Vec<(f64, f64)>,
}

impl FrictionHeldJaws {
    fn held_apart(&self) -> bool {
        self.grip_z.is_some_and(|z| self.rig.pose().z < z + 3.0)
    }
}
impl SensorStream for FrictionHeldJaws {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        let mut s = self.rig.next_sample()?;
        for f in &mut s.fingers {
            f.t1 = 0.0;
        }
        Ok(s)
    }
    ffpick::forward_rig!(self.rig => link_health);
}
impl Arm for FrictionHeldJaws {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        if self.grip_z.is_some()
            && let Some((_, top)) = self.lifts.last_mut()
        {
            *top = top.max(target.z);
        }
        self.rig.servo(target)
    }
    ffpick::forward_rig!(self.rig => pose, halt);
}
impl Gripper for FrictionHeldJaws {
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if self.grip_z.is_none() {
            let z = self.rig.pose().z;
            self.grip_z = Some(z);
            self.lifts.push((z, z));
        }
        // Closed without catching anything: the pile rig's jaws just run shut.
        let _ = force_n;
        self.rig.open_to(0.0, speed_mm_s)
    }
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        // The close pauses with `open_to(current width)` and `grip` closes with `open_to(0)`;
        // only a real reopening ends the grip.
        if width_mm >= self.open_width {
            self.grip_z = None;
        }
        self.opened.push((width_mm, self.rig.pose().z));
        self.rig.open_to(width_mm, speed_mm_s)
    }
    fn jaw_width(&self) -> f64 {
        if self.held_apart() {
            self.rig.jaw_width().max(2.0)
        } else {
            self.rig.jaw_width()
        }
    }
    ffpick::forward_rig!(self.rig => jaws_busy);
}
impl Rig for FrictionHeldJaws {
    ffpick::forward_rig!(self.rig => Rig);
}

impl FrictionHeldJaws {
    fn new(p: &Profile) -> FrictionHeldJaws {
        FrictionHeldJaws {
            rig: PileRig::new(p),
            open_width: p.grasp().open_width_mm,
            grip_z: None,
            lifts: vec![],
            opened: vec![],
        }
    }
}

#[test]
fn jaws_that_shut_on_the_way_up_end_the_check_lift_there() {
    let p = small_campaign("m6-sim", 1, false)
        .edited(|r| r.grasp.straddle_after_lift_shut = false)
        .unwrap();
    assert!(p.grasp().check_lift_mm > 10.0);
    let mut lifted = 0;
    for seed in 0..3 {
        let mut rig = FrictionHeldJaws::new(&p);
        let (out, events) = run(&mut rig, &p, seed);
        assert_eq!(out.end, TaskEnd::AttemptsExhausted, "seed {seed}");
        assert!(
            !events
                .iter()
                .any(|e| matches!(e, Event::GraspCheck { which: 2, .. }))
        );
        for a in &out.attempts {
            assert_eq!(a.checks, None);
            assert_ne!(a.outcome, Some(ffpick::pipeline::AttemptOutcome::Held));
            // The record says how high the jaws shut: under the 3 mm over where the grip began
            // (the feedback may have raised the hand during the close), plus braking.
            if a.outcome == Some(ffpick::pipeline::AttemptOutcome::ShutOnLift) {
                let up = a.lift_shut_mm.expect("a shut lift records its height");
                assert!(up > 0.0 && up < 4.0, "seed {seed}: shut {up} mm up");
            } else {
                assert_eq!(a.lift_shut_mm, None);
            }
        }
        // The lift ends where the tips meet (3 mm up, plus braking), not after check_lift_mm.
        for &(z0, top) in &rig.lifts {
            assert!(top - z0 < 4.0, "seed {seed}: lifted {:.1} mm", top - z0);
        }
        let checked = events
            .iter()
            .filter(|e| matches!(e, Event::GraspCheck { which: 1, .. }))
            .count();
        // Every close that reached check 1 ended as jaws shut on the lift, none as plain air.
        let shut = out
            .attempts
            .iter()
            .filter(|a| a.outcome == Some(ffpick::pipeline::AttemptOutcome::ShutOnLift))
            .count();
        assert_eq!(shut, checked, "seed {seed}");
        lifted += checked;
    }
    assert!(lifted > 0, "no close reached the lift");
}

#[test]
fn jaws_that_shut_on_the_way_up_go_back_down_straddle_and_close_once_more() {
    let p = small_campaign("m6-sim", 1, false)
        .edited(|r| r.grasp.straddle_after_lift_shut = true)
        .unwrap();
    let w = p.grasp().straddle_width_mm.expect("m6-sim straddles");
    let mut regripped = 0;
    for seed in 0..3 {
        let mut rig = FrictionHeldJaws::new(&p);
        let (out, events) = run(&mut rig, &p, seed);
        assert_eq!(out.end, TaskEnd::AttemptsExhausted, "seed {seed}");
        let mut checks_per_attempt = std::collections::BTreeMap::<u32, usize>::new();
        let mut attempt = 0;
        for e in &events {
            match e {
                Event::AttemptStarted { attempt: a, .. } => attempt = *a,
                Event::GraspCheck { which: 1, .. } => {
                    *checks_per_attempt.entry(attempt).or_default() += 1
                }
                _ => {}
            }
        }
        for (i, a) in out.attempts.iter().enumerate() {
            let checks = checks_per_attempt
                .get(&(i as u32 + 1))
                .copied()
                .unwrap_or(0);
            // A lift that shut goes back down once: two check 1s, never three.
            assert_eq!(a.regripped, checks == 2, "seed {seed} attempt {i}");
            assert!(checks <= 2, "seed {seed} attempt {i}: {checks} check 1s");
            if a.regripped {
                assert_eq!(
                    a.outcome,
                    Some(ffpick::pipeline::AttemptOutcome::ShutOnLift)
                );
            }
        }
        regripped += out.attempts.iter().filter(|a| a.regripped).count();
        // Each regrip spread to the straddle width down where the jaws had closed (the tips
        // touch the pile again at most a few mm above it), not up where they shut.
        for &(z0, _) in rig.lifts.iter().filter(|&&(z0, top)| top - z0 > 2.0) {
            let spreads: Vec<f64> = rig
                .opened
                .iter()
                .filter(|&&(width, z)| (width - w).abs() < 1e-9 && (z - z0).abs() < 3.0)
                .map(|&(_, z)| z)
                .collect();
            assert!(!spreads.is_empty(), "seed {seed}: no spread near z {z0:.1}");
        }
    }
    assert!(regripped > 0, "no lift shut");
}

#[test]
fn retries_start_their_descent_just_above_the_highest_contact() {
    let base = small_campaign("m6-sim", 1, false)
        .edited(|r| r.control.retry_clearance_mm = None)
        .unwrap();
    let approach = base.rig().bin.center_mm[2] + base.control().approach_height_mm;
    let starts = |p: &Profile| {
        let mut out = vec![];
        for seed in 0..6 {
            let (_, events) = run(&mut PileRig::new(p), p, seed);
            let mut top: Option<f64> = None;
            for e in &events {
                match e {
                    Event::AttemptStarted { attempt, start } if *attempt > 1 => {
                        out.push((start.z, top))
                    }
                    Event::Contact { pose, .. } => {
                        top = Some(top.map_or(pose.z, |z| z.max(pose.z)))
                    }
                    _ => {}
                }
            }
        }
        out
    };
    // Without the key every retry feels for the pile from the approach height.
    let plain = starts(&base);
    assert!(plain.iter().any(|(z, top)| *z == approach && top.is_some()));
    let p = base
        .edited(|r| r.control.retry_clearance_mm = Some(5.0))
        .unwrap();
    let mut lowered = 0;
    for (z, top) in starts(&p) {
        // A re-seat after a ride-over starts where the hand is, inside the pile.
        if let Some(top) = top
            && z > top
        {
            assert!(z <= top + 5.0 + 1e-9, "start {z} above {top} + 5");
            lowered += (z < approach) as u32;
        }
    }
    assert!(lowered > 0, "no retry started below the approach height");
}

/// Over `seeds` 5-DoF tasks on the pile rig: doubles placed, grasps holding two or more after
/// the lift, and grasps dropped back for `reason` (each asserted to hold two or more).
fn doubles_and_dropped(p: &Profile, seeds: u64, reason: RetryReason) -> (u32, u32, u32) {
    let (mut placed_many, mut held_many, mut dropped) = (0, 0, 0);
    for seed in 0..seeds {
        let mut rig = PileRig::new(p);
        let (out, _) = run(&mut rig, p, seed);
        placed_many += u32::from(out.placed_true.unwrap() > 1);
        for a in &out.attempts {
            let many = a.held_after_lift.unwrap_or(0) > 1;
            held_many += u32::from(many);
            if a.retry == Some(reason) {
                assert!(
                    many,
                    "seed {seed}: a single was dropped as {reason:?}: {a:?}"
                );
                dropped += 1;
            }
        }
    }
    (placed_many, held_many, dropped)
}

#[test]
fn jaws_held_wider_than_one_bolt_drop_back_and_retry() {
    let off = small_campaign("m6-sim", 1, false);
    let (placed_many, held_many, too_wide) = doubles_and_dropped(&off, 40, RetryReason::TooWide);
    assert!(placed_many > 0, "the pile rig placed no doubles to catch");
    assert_eq!(too_wide, 0);
    assert!(held_many >= placed_many);

    let d = off.object().screw_diameter_mm;
    let on = off
        .edited(|r| r.grasp.max_grip_width_mm = Some(1.5 * d))
        .unwrap();
    let (placed_many, held_many, too_wide) = doubles_and_dropped(&on, 40, RetryReason::TooWide);
    assert_eq!(placed_many, 0);
    assert!(too_wide > 0);
    assert_eq!(too_wide, held_many, "every double is caught at the check");
}

#[test]
fn sheets_carrying_more_than_one_bolt_drop_back_and_retry() {
    let off = small_campaign("m6-sim", 1, false);
    assert!(off.grasp().max_load_bolts.is_none());
    let (placed_many, _, too_heavy) = doubles_and_dropped(&off, 40, RetryReason::TooHeavy);
    assert!(placed_many > 0, "the pile rig placed no doubles to catch");
    assert_eq!(too_heavy, 0);

    let on = off.edited(|r| r.grasp.max_load_bolts = Some(1.5)).unwrap();
    let (placed_many, held_many, too_heavy) = doubles_and_dropped(&on, 40, RetryReason::TooHeavy);
    assert_eq!(placed_many, 0);
    assert!(too_heavy > 0);
    assert_eq!(too_heavy, held_many, "every double is weighed at check 2");
    // Every grasp that reached the weighing says what it weighed, singles near one bolt.
    let (out, _) = run(&mut PileRig::new(&on), &on, 3);
    let loads: Vec<_> = out.attempts.iter().filter_map(|a| a.load_bolts).collect();
    assert!(!loads.is_empty());
    assert!(loads.iter().all(|l| (0.5..=1.5).contains(l)), "{loads:?}");
    assert!(out.attempts.iter().all(|a| !a.load_saturated));
    // A rest just above the sensor's floor (d_ref shifted to keep the press): the loaded
    // sheets clip, the grasps weigh light, and the record says why.
    let s = on.sensor();
    let rest = s.depression_min_mm + 0.02;
    let shift = 2.0 * (s.depression_rest_mm - rest);
    let low = on
        .edited(|r| {
            r.sensor.depression_rest_mm = rest;
            r.control.d_ref_mm -= shift;
        })
        .unwrap();
    let (out, _) = run(&mut PileRig::new(&low), &low, 3);
    let weighed: Vec<_> = out
        .attempts
        .iter()
        .filter(|a| a.load_bolts.is_some())
        .collect();
    assert!(!weighed.is_empty());
    assert!(
        weighed
            .iter()
            .all(|a| a.load_saturated && a.load_bolts.unwrap() < 0.5),
        "{weighed:?}"
    );
}

/// The pile rig's estimator with a fixed evidence for every trace.
struct WithEvidence(FreqEstimator, f64);
impl CountEstimator for WithEvidence {
    fn estimate(
        &self,
        trace: &ffpick::trace::Trace,
    ) -> Result<ffpick::counting::CountEstimate, ffpick::counting::CountError> {
        self.0.estimate(trace)
    }
    fn decide(
        &self,
        trace: &ffpick::trace::Trace,
    ) -> Result<ffpick::counting::Decided, ffpick::counting::CountError> {
        Ok(ffpick::counting::Decided {
            estimate: self.0.estimate(trace)?,
            decisions: None,
            evidence: Some(self.1),
        })
    }
    fn model_hash(&self) -> String {
        self.0.model_hash()
    }
}

/// (tasks placed, attempts dropped back as unfamiliar, attempts with a recorded evidence).
fn unfamiliar_runs(p: &Profile, evidence: f64) -> (usize, usize, usize) {
    let est = WithEvidence(FreqEstimator::new(p), evidence);
    let (mut placed, mut unfamiliar, mut recorded) = (0, 0, 0);
    for seed in 0..20 {
        let mut rig = PileRig::new(p);
        let out = run_task(
            &mut rig,
            p,
            Some(&est),
            seed,
            &AtomicBool::new(false),
            &mut |_| {},
        )
        .unwrap();
        placed += usize::from(out.end == TaskEnd::Placed);
        for a in &out.attempts {
            unfamiliar += usize::from(a.retry == Some(RetryReason::Unfamiliar));
            recorded += usize::from(a.evidence.is_some());
        }
    }
    (placed, unfamiliar, recorded)
}

#[test]
fn a_count_without_evidence_is_dropped_back_never_placed() {
    let p = small_campaign("m6-sim", 1, true);
    let off = p.edited(|r| r.estimator.min_evidence = None).unwrap();
    let on = p.edited(|r| r.estimator.min_evidence = Some(0.05)).unwrap();
    // Without the key nothing is recorded or dropped; with it, evidence above the bound places
    // as before and evidence under it places nothing.
    let (placed, unfamiliar, recorded) = unfamiliar_runs(&off, 0.0);
    assert!(placed > 0);
    assert_eq!((unfamiliar, recorded), (0, 0));
    let (placed_ok, unfamiliar, recorded) = unfamiliar_runs(&on, 0.5);
    assert_eq!((placed_ok, unfamiliar), (placed, 0));
    assert!(recorded > 0);
    let (placed, unfamiliar, _) = unfamiliar_runs(&on, 0.01);
    assert_eq!(placed, 0);
    assert!(unfamiliar > 0);
}

#[test]
fn each_seat_records_how_far_it_went_below_the_first_contact() {
    let p = small_campaign("m6-sim", 1, false);
    let (mut seated, mut unseated, mut deep) = (0, 0, 0);
    for seed in 0..6 {
        let (out, events) = run(&mut PileRig::new(&p), &p, seed);
        // Per attempt: the hand height at its first contact and where the feedback ended.
        let mut seats = vec![];
        let mut contact_z = None;
        for e in &events {
            match e {
                Event::AttemptStarted { .. } => contact_z = None,
                Event::Contact { pose, .. } => contact_z = Some(pose.z),
                Event::Settled { converged, pose } => {
                    seats.push((contact_z.unwrap(), *converged, pose.z))
                }
                _ => {}
            }
        }
        let recorded: Vec<_> = out
            .attempts
            .iter()
            .filter(|a| a.contact_s.is_some())
            .collect();
        assert_eq!(recorded.len(), seats.len(), "seed {seed}");
        for (a, (top, converged, z)) in recorded.into_iter().zip(seats) {
            if converged {
                let depth = a.seat_depth_mm.expect("a converged seat has a depth");
                assert!((depth - (top - z)).abs() < 1e-3, "{depth} vs {top} − {z}");
                seated += 1;
                deep += (depth > 0.5) as u32;
            } else {
                assert_eq!(a.seat_depth_mm, None);
                unseated += 1;
            }
        }
    }
    println!("{seated} seated ({deep} deeper than 0.5 mm), {unseated} not");
    assert!(seated > 0 && deep > 0, "{seated} seated, {deep} deep");
}
