//! Grips that empty after the checks passed (the pile test rig, `common::pile_rig`): in the
//! move-and-stop, in transport, over the output bin or just short of it — never placed unless the
//! bolt lands in the output bin, and the record says where it landed.

use crate::common::pile_rig::{PileRig, run_recorded as run, small_campaign};
use ffpick::pipeline::{Event, RetryReason, TaskEnd};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Gripper, GroundTruth, Rig, RigError, SensorStream};
use ffpick::sensor::Sample;

/// A rig whose grip empties: from the set-point at which `trigger(previous, target)` first says
/// so until the jaws open, both sheets read no squeeze (the fingertips still ring, so an estimator
/// alone would still count one bolt). Records the hand's y wherever the jaws opened. Its ground
/// truth has the lost bolt in the output bin [`LANDS_AFTER_SAMPLES`] after the grip emptied,
/// wherever that was.
struct EmptiedGrip {
    rig: PileRig,
    trigger: fn(Option<Pose>, Pose) -> bool,
    last: Option<Pose>,
    empty: bool,
    opened_at_y: Vec<f64>,
    samples: u64,
    emptied_at_sample: Option<u64>,
}

/// 0.6 s of 5 ms samples: the fall from the rim and the bounces until the bolt lies still.
const LANDS_AFTER_SAMPLES: u64 = 120;

impl EmptiedGrip {
    fn new(p: &Profile, trigger: fn(Option<Pose>, Pose) -> bool) -> EmptiedGrip {
        EmptiedGrip {
            rig: PileRig::new(p),
            trigger,
            last: None,
            empty: false,
            opened_at_y: vec![],
            samples: 0,
            emptied_at_sample: None,
        }
    }
}
impl SensorStream for EmptiedGrip {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.samples += 1;
        let mut s = self.rig.next_sample()?;
        if self.empty {
            for f in &mut s.fingers {
                f.t1 = 0.0;
            }
        }
        Ok(s)
    }
    ffpick::forward_rig!(self.rig => link_health);
}
impl Arm for EmptiedGrip {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        if !self.empty && (self.trigger)(self.last, target) {
            self.empty = true;
            self.emptied_at_sample = Some(self.samples);
        }
        self.last = Some(target);
        self.rig.servo(target)
    }
    ffpick::forward_rig!(self.rig => pose, halt);
}
impl Gripper for EmptiedGrip {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.empty = false;
        self.opened_at_y.push(self.rig.pose().y);
        self.rig.open_to(width_mm, speed_mm_s)
    }
    ffpick::forward_rig!(self.rig => grip, jaw_width, jaws_busy);
}
impl Rig for EmptiedGrip {
    ffpick::forward_rig!(self.rig => describe, begin_task, stage_grasp, between_tips, shutdown);
    fn ground_truth(&self) -> Option<GroundTruth> {
        let landed = self
            .emptied_at_sample
            .is_some_and(|e| self.samples - e >= LANDS_AFTER_SAMPLES);
        Some(GroundTruth {
            held: 0,
            in_output_bin: u32::from(landed),
            lost: 0,
        })
    }
}

/// Empties on every move-and-stop: the first set-point step longer than any transit's (the move
/// runs at 240 mm/s, transits at 200).
fn on_the_move_and_stop(last: Option<Pose>, target: Pose) -> bool {
    last.is_some_and(|l| (target.x - l.x).abs() > 1.1)
}

#[test]
fn a_grip_emptied_by_the_move_and_stop_is_not_placed() {
    let p = small_campaign("m6-sim", 1, true);
    let period_mm = p.move_stop().speed_mm_s * p.period_s();
    assert!(period_mm > 1.1 && p.grasp().travel_speed_mm_s * p.period_s() < 1.1);
    let mut estimated = 0;
    for seed in 0..4 {
        let mut rig = EmptiedGrip::new(&p, on_the_move_and_stop);
        let (out, events) = run(&mut rig, &p, seed);
        assert_eq!(out.end, TaskEnd::AttemptsExhausted, "seed {seed}");
        for a in out.attempts.iter().filter(|a| a.estimate.is_some()) {
            estimated += 1;
            let c = a.checks.unwrap();
            assert!(c.after_move_stop.unwrap() < p.grasp().l2_threshold);
            assert_eq!(a.retry, Some(RetryReason::LostInMoveStop));
        }
        assert!(
            events
                .iter()
                .any(|e| matches!(e, Event::GraspCheck { which: 3, .. }))
                == out.attempts.iter().any(|a| a.estimate.is_some())
        );
    }
    assert!(estimated > 0, "no attempt reached the move-and-stop");
}

/// Empties halfway between the bins' centres (y −60 and 70 in the sim profiles).
fn halfway_to_the_output_bin(_: Option<Pose>, target: Pose) -> bool {
    target.y > 5.0
}

/// Empties 10 mm before the output bin's centre.
fn just_over_the_output_bin(_: Option<Pose>, target: Pose) -> bool {
    target.y > 60.0
}

#[test]
fn a_grip_emptied_in_transport_opens_over_the_pick_bin_and_retries() {
    let p = small_campaign("m6-sim", 1, false);
    let (pick, out) = (p.rig().bin.center_mm[1], p.rig().output_bin.center_mm[1]);
    assert_eq!((pick + out) / 2.0, 5.0);
    let mut reached = 0;
    for seed in 0..4 {
        let mut rig = EmptiedGrip::new(&p, halfway_to_the_output_bin);
        let (outcome, events) = run(&mut rig, &p, seed);
        assert_eq!(outcome.end, TaskEnd::AttemptsExhausted, "seed {seed}");
        for a in outcome.attempts.iter().filter(|a| a.grasped) {
            reached += 1;
            let c = a.checks.unwrap();
            assert!(c.before_place.unwrap() < p.grasp().l2_threshold);
            assert_eq!(a.retry, Some(RetryReason::LostInTransport));
        }
        // Nothing is ever released over the output bin.
        assert!(
            rig.opened_at_y.iter().all(|&y| y < (pick + out) / 2.0),
            "seed {seed}: {:?}",
            rig.opened_at_y
        );
        assert_eq!(
            events
                .iter()
                .filter(|e| matches!(e, Event::GraspCheck { which: 4, .. }))
                .count(),
            outcome.attempts.iter().filter(|a| a.grasped).count()
        );
        assert!(!events.iter().any(|e| matches!(e, Event::Placed { .. })));
    }
    assert!(reached > 0, "no attempt reached the output bin");
}

/// Four tasks on a rig whose grip empties where `trigger` says: for each task that placed (the
/// grip found empty by check 4, no retry for a loss in transport), the y where it let go.
fn placed_after_emptying(p: &Profile, trigger: fn(Option<Pose>, Pose) -> bool) -> Vec<f64> {
    let mut ys = Vec::new();
    for seed in 0..4 {
        let mut rig = EmptiedGrip::new(p, trigger);
        let (outcome, events) = run(&mut rig, p, seed);
        if outcome.end != TaskEnd::Placed {
            continue;
        }
        let last = outcome.attempts.last().unwrap();
        assert!(last.checks.unwrap().before_place.unwrap() < p.grasp().l2_threshold);
        assert!(
            outcome
                .attempts
                .iter()
                .all(|a| a.retry != Some(RetryReason::LostInTransport))
        );
        assert!(events.iter().any(|e| matches!(e, Event::Placed { .. })));
        ys.push(last.emptied_at_xy.unwrap()[1]);
    }
    ys
}

#[test]
fn a_grip_emptied_over_the_output_bin_counts_as_placed() {
    let p = small_campaign("m6-sim", 1, false);
    let out = p.rig().output_bin.center_mm[1];
    assert_eq!(out, 70.0);
    let ys = placed_after_emptying(&p, just_over_the_output_bin);
    assert!(ys.len() >= 2, "placed {}", ys.len());
    assert!(ys.iter().all(|y| (out - 10.0..=out).contains(y)), "{ys:?}");
}

#[test]
fn the_record_reads_where_a_lost_bolt_landed_once_it_has_landed() {
    let p = small_campaign("m6-sim", 1, false);
    let mut seen = 0;
    for seed in 0..4 {
        let mut rig = EmptiedGrip::new(&p, just_over_the_output_bin);
        let (outcome, _) = run(&mut rig, &p, seed);
        for a in outcome
            .attempts
            .iter()
            .filter(|a| a.emptied_at_xy.is_some())
        {
            seen += 1;
            // Check 4 ends 0.45 s after the grip emptied 10 mm short of the bin's centre;
            // the bolt lies still only after that.
            assert_eq!(a.true_in_output_bin, Some(1), "seed {seed}: {a:?}");
        }
    }
    assert!(seen >= 2, "emptied {seen}");
}

/// Empties 5 mm before the output bin's near wall (y 45), at transport speed.
fn just_short_of_the_output_bin(_: Option<Pose>, target: Pose) -> bool {
    target.y > 40.0
}

#[test]
fn a_grip_emptied_at_speed_just_short_of_the_output_bin_lands_in_it_and_counts_as_placed() {
    let p = small_campaign("m6-sim", 1, false);
    let near_wall = p.rig().output_bin.center_mm[1] - p.rig().output_bin.size_mm[1] / 2.0;
    assert_eq!(near_wall, 45.0);
    let ys = placed_after_emptying(&p, just_short_of_the_output_bin);
    assert!(ys.len() >= 2, "placed {}", ys.len());
    // Let go outside the walls: only the fall carries the bolt in.
    assert!(ys.iter().all(|y| (40.0..near_wall).contains(y)), "{ys:?}");
}
