//! The tests' fake rig: no physics, no pile. The hand is wherever it was last told to be, the
//! jaws are idle at a fixed width, a staged grasp is only remembered, and both fingers read what
//! the test's [`Fingers`] function makes of the moment. A sample comes every 5 ms.

use ffpick::pose::Pose;
use ffpick::rig::{Arm, GraspPose, Gripper, GroundTruth, Rig, RigError, SensorStream};
use ffpick::sensor::{FingerReading, Sample};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Sample period, s.
pub const PERIOD_S: f64 = 0.005;

/// What the fingers can depend on at a sample.
#[derive(Debug, Clone, Copy)]
pub struct Moment {
    /// Sample time, s (the first sample is at one period).
    pub t: f64,
    /// Time since the hand stopped after its last move, s (`None` while moving or before any).
    pub since_stop: Option<f64>,
    /// Bolts staged by the last `stage_grasp` (0 without one).
    pub staged: u32,
}

/// Both fingers' reading at a moment.
pub type Fingers = fn(&Moment) -> FingerReading;

pub struct FakeRig {
    fingers: Fingers,
    describe: &'static str,
    seq: u64,
    pose: Pose,
    last: Pose,
    stopped_at: Option<f64>,
    /// `servo` calls so far.
    pub servo_calls: usize,
    /// The last staged grasp.
    pub staged: Option<(u32, GraspPose)>,
    /// `false`: `stage_grasp` is unsupported, as on the real rig.
    pub can_stage: bool,
    /// Ground truth: `Some(true)` when the staged bolts slip out, `None` for a rig that cannot
    /// tell.
    pub drops: Option<bool>,
    /// Jaw width, mm.
    pub jaw_width: f64,
    /// Set by `shutdown`.
    pub shut: Arc<AtomicBool>,
}

impl FakeRig {
    /// A rig called `describe` at `pose` whose fingers read `fingers`; it can stage grasps and
    /// has no ground truth.
    pub fn new(describe: &'static str, pose: Pose, fingers: Fingers) -> FakeRig {
        FakeRig {
            fingers,
            describe,
            seq: 0,
            pose,
            last: pose,
            stopped_at: None,
            servo_calls: 0,
            staged: None,
            can_stage: true,
            drops: None,
            jaw_width: 0.0,
            shut: Arc::default(),
        }
    }
}

impl SensorStream for FakeRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.seq += 1;
        let t = self.seq as f64 * PERIOD_S;
        let moved = self.pose.distance_mm(&self.last) > 1e-9;
        self.last = self.pose;
        if moved {
            self.stopped_at = None;
        } else if self.stopped_at.is_none() && self.servo_calls > 0 {
            self.stopped_at = Some(t);
        }
        let f = (self.fingers)(&Moment {
            t,
            since_stop: self.stopped_at.map(|t0| t - t0),
            staged: self.staged.map_or(0, |s| s.0),
        });
        Ok(Sample {
            seq: self.seq,
            t,
            fingers: [f, f],
            saturated: 0,
        })
    }
}

impl Arm for FakeRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.servo_calls += 1;
        self.pose = target;
        Ok(())
    }
    fn pose(&self) -> Pose {
        self.pose
    }
    fn halt(&mut self) -> Result<(), RigError> {
        Ok(())
    }
}

impl Gripper for FakeRig {
    fn open_to(&mut self, _: f64, _: f64) -> Result<(), RigError> {
        Ok(())
    }
    fn grip(&mut self, _: f64, _: f64) -> Result<(), RigError> {
        Ok(())
    }
    fn jaw_width(&self) -> f64 {
        self.jaw_width
    }
    fn jaws_busy(&self) -> bool {
        false
    }
}

impl Rig for FakeRig {
    fn describe(&self) -> String {
        self.describe.into()
    }
    fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        if !self.can_stage {
            return Err(RigError::Unsupported("staged grasps"));
        }
        self.staged = Some((count, pose));
        Ok(())
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        let staged = self.staged.map_or(0, |s| s.0);
        self.drops.map(|d| GroundTruth {
            held: if d { 0 } else { staged },
            ..GroundTruth::default()
        })
    }
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.shut.store(true, Ordering::SeqCst);
        Ok(())
    }
}
