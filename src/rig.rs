//! The small traits through which the pipeline drives any rig — the physics simulation, the real
//! COBOTTA with TK-01 sensors, or a replay. Time is the sensor stream: the pipeline advances one
//! 5 ms sample at a time, so a simulated rig runs as fast as it can compute and stays deterministic.

use crate::pose::Pose;
use crate::sensor::Sample;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    #[error("sensor link: {0}")]
    Sensor(String),
    #[error("sensor watchdog: no fresh sample for {0:.1} ms while moving; arm halted")]
    Watchdog(f64),
    #[error("robot: {0}")]
    Robot(String),
    #[error("command refused: {0}")]
    Refused(String),
    #[error("{0} is not available on this rig")]
    Unsupported(&'static str),
    #[error("stopped by the operator")]
    Stopped,
    #[error("simulation: {0}")]
    Sim(String),
}

/// Streams both fingers' TK-01 readings. `next_sample` is the pipeline's clock tick: a real rig
/// blocks until the next frame pair arrives; a simulated one steps physics to the next 5 ms.
pub trait SensorStream {
    fn next_sample(&mut self) -> Result<Sample, RigError>;
    /// Frame and timing statistics of the link (all zero on a simulated rig).
    fn link_health(&self) -> LinkHealth {
        LinkHealth::default()
    }
}

/// Cartesian motion of the hand.
pub trait Arm {
    /// The newest set-point; the rig tracks it from the next sample on within its own speed and
    /// acceleration limits (slave mode on the COBOTTA). Out-of-workspace targets are refused.
    fn servo(&mut self, target: Pose) -> Result<(), RigError>;
    /// Last measured (or simulated) hand pose.
    fn pose(&self) -> Pose;
    /// Stop now and hold position.
    fn halt(&mut self) -> Result<(), RigError>;
}

/// The parallel electric gripper carrying the two F-Fingers.
pub trait Gripper {
    /// Position mode: move the jaws to `width_mm` between fingertips.
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError>;
    /// Force mode: close until the jaws push with `force_n` (or reach their stroke end).
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError>;
    fn jaw_width(&self) -> f64;
    /// True while the jaws are still travelling.
    fn jaws_busy(&self) -> bool;
}

/// The paper's four single-bolt grasp poses (Fig. 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
pub enum GraspPose {
    /// Pose 1: head grasped, bolt horizontal.
    HeadHorizontal = 1,
    /// Pose 2: head grasped, bolt vertical.
    HeadVertical = 2,
    /// Pose 3: shaft grasped, bolt horizontal.
    ShaftHorizontal = 3,
    /// Pose 4: shaft grasped, bolt vertical.
    ShaftVertical = 4,
}

impl GraspPose {
    pub const ALL: [GraspPose; 4] = [
        GraspPose::HeadHorizontal,
        GraspPose::HeadVertical,
        GraspPose::ShaftHorizontal,
        GraspPose::ShaftVertical,
    ];

    pub fn number(self) -> u8 {
        self as u8
    }

    pub fn from_number(n: u8) -> Option<GraspPose> {
        GraspPose::ALL.get((n as usize).wrapping_sub(1)).copied()
    }

    pub fn describe(self) -> &'static str {
        match self {
            GraspPose::HeadHorizontal => "head grasped, bolt horizontal",
            GraspPose::HeadVertical => "head grasped, bolt vertical",
            GraspPose::ShaftHorizontal => "shaft grasped, bolt horizontal",
            GraspPose::ShaftVertical => "shaft grasped, bolt vertical",
        }
    }
}

/// What really happened, known only to a simulated rig; used for scoring, never by the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Bolts currently held between the fingertips (lifted clear of everything else).
    pub held: u32,
    /// Bolts lying in the output bin.
    pub in_output_bin: u32,
    /// Bolts outside both bins (dropped on the table).
    pub lost: u32,
}

/// Frame counters and loop timing of a real sensor link.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LinkHealth {
    pub frames_ok: u64,
    pub frames_malformed: u64,
    pub frames_out_of_range: u64,
    pub frames_dropped: u64,
    /// Measured sample rate, Hz.
    pub rate_hz: f64,
    /// Sample period jitter percentiles, ms.
    pub jitter_p50_ms: f64,
    pub jitter_p99_ms: f64,
    pub jitter_max_ms: f64,
    /// Cycles whose period exceeded 1.5 × the nominal one.
    pub missed_cycles: u64,
}

/// A complete rig.
pub trait Rig: SensorStream + Arm + Gripper + Send {
    /// A short description for screens and records ("sim M6 60 bolts seed 1", "COBOTTA 192.168.0.1").
    fn describe(&self) -> String;

    /// Start task `task_seed`: a simulated rig restores its settled pile and reseeds its noise, so
    /// tasks are independent of each other and of the order they run in. No-op on real hardware.
    fn begin_task(&mut self, _task_seed: u64) -> Result<(), RigError> {
        Ok(())
    }

    /// Put `count` bolts between the open fingers in `pose` and close (dataset capture). On the real
    /// rig the technician does this by hand, so it is unsupported there.
    fn stage_grasp(&mut self, _count: u32, _pose: GraspPose) -> Result<(), RigError> {
        Err(RigError::Unsupported("staged grasps"))
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        None
    }

    /// Orderly end of use: halt, leave slave mode, release the arm. Called on quit and on errors.
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.halt()
    }
}
