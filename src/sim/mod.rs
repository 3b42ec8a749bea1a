//! The simulated rig: a rapier3d bin of bolts, the F-Finger gripper and the TK-01 readout.
//!
//! - [`world`]: units (mm), solver settings, table and bins.
//! - [`bolt`]: the compound bolt body. [`pile`]: drop, settle, in-process cache.
//! - [`hand`]: kinematic hand, jaws, fingertips on spring-damper joints.
//! - [`readout`]: joint deflection → TK-01 sample. [`staging`]: staged grasps for capture.
//! - [`truth`]: ground truth for scoring. [`speed`]: timing helpers for `ffpick bench`.
//!
//! Time advances only in [`SensorStream::next_sample`] (5 ms of physics per sample), and a task
//! depends only on the settled pile and its task seed, so runs are bit-identical.

pub mod bolt;
pub mod hand;
pub mod inhand;
pub mod pile;
pub mod readout;
pub mod speed;
pub mod staging;
pub mod truth;
pub mod world;

use crate::pose::Pose;
use crate::profile::{
    BinSection, FingerSection, GraspSection, ObjectSection, Profile, SafetySection, SheetSection,
    SimRigSection,
};
use crate::rig::{Arm, BetweenTips, GraspPose, Gripper, GroundTruth, Rig, RigError, SensorStream};
use crate::rng::Rng;
use crate::sensor::{Deflection, Sample, Tk01};
use hand::{Hand, JawMode, STROKE_MM};
use nalgebra::{Isometry3, UnitQuaternion};
use rapier3d::prelude::*;
use std::sync::Arc;

pub use pile::{SettleStats, Snapshot};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("profile {0} has no [rig.sim] table")]
    NoSimSection(String),
    #[error("profile {file}: {reason}")]
    Profile { file: String, reason: String },
}

/// The simulated rig. One per thread; the settled pile is shared between all of them.
pub struct SimRig {
    object: ObjectSection,
    finger: FingerSection,
    sheet: SheetSection,
    safety: SafetySection,
    sim: SimRigSection,
    bins: [BinSection; 2],
    tk01: Tk01,
    approach_height_mm: f64,
    open_width_mm: f64,
    grasp: GraspSection,
    move_distance_mm: f64,
    period_s: f64,
    steps_per_sample: u32,
    pile: Arc<Snapshot>,
    world: PhysicsWorld,
    hand: Hand,
    /// Pile bolts, then staged ones.
    bolts: Vec<RigidBodyHandle>,
    rng: Rng,
    /// Seed of the current task (staged grasps draw their placement from it).
    task_seed: u64,
    seq: u64,
    t: f64,
    last: [Deflection; 2],
    /// The gauge block of an identification, if one is held between the tips.
    gauge: Option<RigidBodyHandle>,
}

impl SimRig {
    /// Build the rig of a profile and start task 0 (the pile is settled on first use).
    pub fn new(profile: &Profile) -> Result<SimRig, SimError> {
        let rig = profile.rig();
        let sim = rig
            .sim
            .clone()
            .ok_or_else(|| SimError::NoSimSection(profile.source.display().to_string()))?;
        let period_s = profile.period_s();
        let steps = (period_s / (sim.dt_ms * 1e-3)).round();
        if steps < 1.0 || ((steps * sim.dt_ms * 1e-3) - period_s).abs() > 1e-9 {
            return Err(SimError::Profile {
                file: profile.source.display().to_string(),
                reason: format!(
                    "rig.sim.dt_ms = {} must divide the sensor period {} ms",
                    sim.dt_ms,
                    profile.sensor().period_ms
                ),
            });
        }
        let bins = [rig.bin.clone(), rig.output_bin.clone()];
        let pile = pile::settled(profile.object(), [&bins[0], &bins[1]], &sim);
        let mut world = pile.to_world(&sim);
        let start = Isometry3::translation(0.0, 0.0, 0.0);
        let hand = Hand::insert(
            &mut world,
            profile.finger(),
            profile.sheet(),
            profile.safety(),
            &start,
            profile.grasp().open_width_mm.min(STROKE_MM),
        );
        let tk01 = Tk01::new(profile.sensor()).with_offsets(sim.sensor_offsets);
        let mut rig = SimRig {
            object: profile.object().clone(),
            finger: profile.finger().clone(),
            sheet: profile.sheet().clone(),
            safety: profile.safety().clone(),
            sim,
            bins,
            tk01,
            approach_height_mm: profile.control().approach_height_mm,
            open_width_mm: profile.grasp().open_width_mm.min(STROKE_MM),
            grasp: profile.grasp().clone(),
            move_distance_mm: profile.move_stop().distance_mm,
            period_s,
            steps_per_sample: steps as u32,
            bolts: pile.bolts.clone(),
            pile,
            world,
            hand,
            rng: Rng::new(0),
            task_seed: 0,
            seq: 0,
            t: 0.0,
            last: [Deflection::default(); 2],
            gauge: None,
        };
        rig.restart(0);
        Ok(rig)
    }

    /// How the shared pile settled.
    pub fn settle_stats(&self) -> SettleStats {
        self.pile.stats
    }

    /// Simulated time since the task began, s.
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// The hand's start pose of a task: above the source bin at the approach height, with a
    /// seeded horizontal offset so tasks on one pile dig in different places (the yaw stays the
    /// bin's, so the move-and-stop runs along the bin's x).
    pub fn start_pose(&self, task_seed: u64) -> Pose {
        let mut r = Rng::new(Rng::derive(task_seed, 0x57a27));
        let bin = &self.bins[0];
        let [sx, sy, _] = bin.size_mm;
        let mx = (sx / 2.0 - 18.0).max(0.0);
        let my = (sy / 2.0 - 18.0).max(0.0);
        let local = nalgebra::Vector3::new(r.range(-mx, mx), r.range(-my, my), 0.0);
        let yaw = UnitQuaternion::from_euler_angles(0.0, 0.0, bin.yaw_deg.to_radians());
        let p = yaw * local;
        Pose {
            x: bin.center_mm[0] + p.x,
            y: bin.center_mm[1] + p.y,
            z: bin.center_mm[2] + self.approach_height_mm,
            rx: 0.0,
            ry: 0.0,
            rz: bin.yaw_deg,
        }
    }

    fn restart(&mut self, task_seed: u64) {
        self.restart_with_hand_at(task_seed, &self.start_pose(task_seed));
    }

    /// Start task `task_seed` (the settled pile restored, the noise reseeded) with the hand at
    /// `hand` instead of the task's start pose: the virtual COBOTTA's world starts each task
    /// where its arm is, since nothing may teleport a real arm.
    pub fn begin_task_with_hand_at(&mut self, task_seed: u64, hand: &Pose) {
        self.restart_with_hand_at(task_seed, hand);
    }

    fn restart_with_hand_at(&mut self, task_seed: u64, hand: &Pose) {
        self.world = self.pile.to_world(&self.sim);
        self.bolts = self.pile.bolts.clone();
        let start = hand.to_isometry();
        self.hand = Hand::insert(
            &mut self.world,
            &self.finger,
            &self.sheet,
            &self.safety,
            &start,
            self.open_width_mm,
        );
        self.rng = Rng::new(Rng::derive(task_seed, 0x007e_015e));
        self.task_seed = task_seed;
        self.seq = 0;
        self.t = 0.0;
        self.last = [Deflection::default(); 2];
        self.gauge = None;
    }

    /// The deflections of both fingers now.
    pub fn deflections(&self) -> [Deflection; 2] {
        let k = self.sheet.d_stiffness_n_per_m;
        [
            readout::deflection(&self.world, &self.hand, 0, k),
            readout::deflection(&self.world, &self.hand, 1, k),
        ]
    }

    /// One physics step with the hand and jaws advanced first.
    fn step_physics(&mut self) {
        let dt = self.world.integration_parameters.dt as f64;
        let squeeze = readout::squeeze_n(&self.world, &self.hand);
        self.hand.advance(&mut self.world, dt, squeeze);
        self.world.step();
        self.t += dt;
        self.last = self.deflections();
    }

    /// Step physics for one sensor period without producing a sample (rig-internal actions).
    pub(crate) fn step_period(&mut self) {
        for _ in 0..self.steps_per_sample {
            self.step_physics();
        }
    }

    /// Stage a grasp exactly in the paper's nominal pose, without the seeded placement jitter
    /// of [`Rig::stage_grasp`] (for physics tests comparing poses and bolt counts).
    pub fn stage_nominal(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        staging::stage_nominal(self, count, pose)
    }

    /// Hang a known weight between the tips (see [`staging::hang_weight`]); 0 removes it.
    pub fn hang_weight(&mut self, mass_g: f64) {
        staging::hang_weight(self, mass_g);
    }

    /// Hold a gauge block of `[width, height]` mm fixed between the tips (see
    /// [`staging::place_gauge`]), or take it away (`None`).
    pub fn set_gauge(&mut self, size_mm: Option<[f64; 2]>) {
        if let Some(g) = self.gauge.take() {
            self.world.remove_body(g);
        }
        if let Some([w, h]) = size_mm {
            self.gauge = Some(staging::place_gauge(self, w, h));
        }
    }

    pub(crate) fn task_seed(&self) -> u64 {
        self.task_seed
    }

    pub(crate) fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    pub(crate) fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    pub(crate) fn hand(&self) -> &Hand {
        &self.hand
    }

    pub(crate) fn world_and_hand(&mut self) -> (&mut PhysicsWorld, &mut Hand) {
        (&mut self.world, &mut self.hand)
    }

    pub(crate) fn add_bolts(&mut self, handles: &[RigidBodyHandle]) {
        self.bolts.extend_from_slice(handles);
    }

    /// Handles of every bolt in the world (pile, then staged).
    pub fn bolt_handles(&self) -> &[RigidBodyHandle] {
        &self.bolts
    }

    /// Base-frame position of each bolt's body origin, mm.
    pub fn bolt_positions(&self) -> Vec<[f64; 3]> {
        self.bolts
            .iter()
            .map(|&h| {
                let t = self.world.bodies[h].translation();
                [t.x as f64, t.y as f64, t.z as f64]
            })
            .collect()
    }

    fn check_workspace(&self, p: &Pose) -> Result<(), RigError> {
        let (lo, hi) = (self.safety.workspace_min_mm, self.safety.workspace_max_mm);
        let v = [p.x, p.y, p.z];
        let finite = v
            .iter()
            .chain([p.rx, p.ry, p.rz].iter())
            .all(|x| x.is_finite());
        if !finite || (0..3).any(|i| v[i] < lo[i] || v[i] > hi[i]) {
            return Err(RigError::Refused(format!(
                "target {p} is outside the workspace {lo:?}..{hi:?}"
            )));
        }
        Ok(())
    }
}

impl SensorStream for SimRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.step_period();
        let s = self
            .tk01
            .sample(self.seq, self.t, self.last, Some(&mut self.rng));
        self.seq += 1;
        Ok(s)
    }
}

impl Arm for SimRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.check_workspace(&target)?;
        let iso = target.to_isometry();
        self.hand.target_pos = iso.translation.vector;
        self.hand.target_rot = iso.rotation;
        Ok(())
    }

    fn pose(&self) -> Pose {
        Pose::from_isometry(&self.hand.iso())
    }

    fn halt(&mut self) -> Result<(), RigError> {
        self.hand.target_pos = self.hand.pos;
        self.hand.target_rot = self.hand.rot;
        Ok(())
    }
}

impl Gripper for SimRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if !(0.0..=STROKE_MM).contains(&width_mm) || (speed_mm_s.is_nan() || speed_mm_s <= 0.0) {
            return Err(RigError::Refused(format!(
                "jaw width {width_mm} mm at {speed_mm_s} mm/s (stroke 0–{STROKE_MM} mm)"
            )));
        }
        self.hand.jaw_mode = JawMode::Position {
            target: width_mm,
            speed: speed_mm_s,
        };
        Ok(())
    }

    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if (force_n.is_nan() || force_n <= 0.0) || (speed_mm_s.is_nan() || speed_mm_s <= 0.0) {
            return Err(RigError::Refused(format!(
                "grip at {force_n} N, {speed_mm_s} mm/s"
            )));
        }
        self.hand.jaw_mode = match self.grasp.width_grip() {
            // The profile's gripper closes to a width and lets the sheets set the force.
            Some(target) => JawMode::Width {
                target,
                speed: speed_mm_s,
                stalled: false,
            },
            None => JawMode::Force {
                force: force_n,
                speed: speed_mm_s,
                reached: false,
            },
        };
        Ok(())
    }

    fn jaw_width(&self) -> f64 {
        self.hand.width
    }

    fn jaws_busy(&self) -> bool {
        self.hand.jaws_busy()
    }
}

impl Rig for SimRig {
    fn describe(&self) -> String {
        format!(
            "sim {} {} bolts seed {}",
            self.object.name, self.sim.bolts, self.sim.seed
        )
    }

    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.restart(task_seed);
        Ok(())
    }

    fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        staging::stage(self, count, pose)
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        Some(truth::ground_truth(self))
    }

    fn between_tips(&self) -> Option<BetweenTips> {
        Some(truth::between_tips(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::Vector;

    /// Every pile bolt is live physics wherever the hand is. Turning bolts away from the
    /// fingertips into fixed bodies (a speed measure this sim once took) pinned whatever a lifted
    /// bolt had to push aside beyond the tips, and on a deep M3 pile most lifts then lost their
    /// bolt: the bolt farthest from the hand must still move when knocked.
    #[test]
    fn a_pile_bolt_far_from_the_hand_still_moves_when_knocked() {
        let p = Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m3-sim.toml"))
            .unwrap()
            .edited(|r| r.rig.sim.as_mut().unwrap().bolts = 20)
            .unwrap();
        let mut rig = SimRig::new(&p).unwrap();
        rig.begin_task(7).unwrap();
        let hand = rig.hand().pos;
        let far = *rig
            .bolt_handles()
            .iter()
            .max_by(|&&a, &&b| {
                let d = |h: RigidBodyHandle| {
                    (world::vec_from(rig.world().bodies[h].translation()) - hand).norm()
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        for _ in 0..10 {
            rig.next_sample().unwrap();
        }
        let before = world::vec_from(rig.world().bodies[far].translation());
        let body = &mut rig.world_mut().bodies[far];
        assert!(
            body.is_dynamic(),
            "the farthest bolt is {:?}",
            body.body_type()
        );
        body.set_linvel(Vector::new(0.0, 0.0, 500.0), true);
        for _ in 0..10 {
            rig.next_sample().unwrap();
        }
        let moved = (world::vec_from(rig.world().bodies[far].translation()) - before).norm();
        assert!(
            moved > 5.0,
            "knocked upward at 500 mm/s, it moved {moved:.3} mm"
        );
    }
}
