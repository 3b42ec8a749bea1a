//! The truth side channel: the virtual COBOTTA knows its world (which bolts are where), a real
//! controller never does. A campaign through the virtual COBOTTA can be scored from it — bolts
//! really placed, held, lost — so the b-CAP + TK-01 path can be compared task by task with the
//! same profile run directly on the simulation. Records scored this way say so
//! ([`SCORED_FROM`]).
//!
//! Each task restarts the virtual world from the settled pile with the task's seed, like the
//! direct simulation does, but with the hand where the arm is ([`HandStays`]): nothing may
//! teleport an arm that a client is servoing.

use super::State;
use crate::pose::Pose;
use crate::rig::{Arm, BetweenTips, GroundTruth, Rig, RigError, SensorStream};
use crate::sensor::Sample;
use crate::sim::SimRig;
use std::sync::{Arc, Mutex};

/// What a record scored from this channel says in its manifest's `scored_from`.
pub const SCORED_FROM: &str = "virtual-cobotta truth";

/// The virtual COBOTTA's backing simulation, restarting each task where the hand is.
pub struct HandStays(pub SimRig);

impl SensorStream for HandStays {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.0.next_sample()
    }
    crate::forward_rig!(self.0 => link_health);
}
impl Arm for HandStays {
    crate::forward_rig!(self.0 => Arm);
}
impl crate::rig::Gripper for HandStays {
    crate::forward_rig!(self.0 => Gripper);
}
impl Rig for HandStays {
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        let at = self.0.pose();
        self.0.begin_task_with_hand_at(task_seed, &at);
        Ok(())
    }
    crate::forward_rig!(self.0 => describe, stage_grasp, ground_truth, between_tips, shutdown);
}

/// A handle on the virtual COBOTTA's world (see [`super::VirtualCobotta::truth_channel`]).
#[derive(Clone)]
pub struct TruthChannel {
    pub(super) state: Arc<Mutex<State>>,
}

impl TruthChannel {
    fn with<T>(&self, f: impl FnOnce(&mut dyn Rig) -> T) -> Option<T> {
        self.state.lock().ok().map(|mut s| f(s.rig.as_mut()))
    }
    pub fn ground_truth(&self) -> Option<GroundTruth> {
        self.with(|r| r.ground_truth()).flatten()
    }
    pub fn between_tips(&self) -> Option<BetweenTips> {
        self.with(|r| r.between_tips()).flatten()
    }
    /// Restart the world for task `task_seed` (see [`HandStays`]).
    pub fn begin_task(&self, task_seed: u64) -> Result<(), RigError> {
        self.with(|r| r.begin_task(task_seed))
            .unwrap_or_else(|| Err(RigError::Sim("the virtual COBOTTA's world is gone".into())))
    }
    /// Where the virtual arm really is.
    pub fn hand(&self) -> Option<Pose> {
        self.with(|r| r.pose())
    }
}

/// A client rig (the COBOTTA rig on the virtual COBOTTA) scored from the truth channel: each
/// task restarts the virtual world, and the ground truth is the virtual world's.
pub struct TruthScored<R: Rig> {
    pub inner: R,
    pub truth: TruthChannel,
}

impl<R: Rig> SensorStream for TruthScored<R> {
    crate::forward_rig!(self.inner => SensorStream);
}
impl<R: Rig> Arm for TruthScored<R> {
    crate::forward_rig!(self.inner => Arm);
}
impl<R: Rig> crate::rig::Gripper for TruthScored<R> {
    crate::forward_rig!(self.inner => Gripper);
}
impl<R: Rig> Rig for TruthScored<R> {
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.inner.begin_task(task_seed)?;
        self.truth.begin_task(task_seed)
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        self.truth.ground_truth()
    }
    fn between_tips(&self) -> Option<BetweenTips> {
        self.truth.between_tips()
    }
    fn describe(&self) -> String {
        format!("{} (scored from {SCORED_FROM})", self.inner.describe())
    }
    crate::forward_rig!(self.inner => stage_grasp, shutdown);
}
