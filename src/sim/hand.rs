//! The hand: a kinematic pose tracking the pipeline's set-points within the safety limits, the
//! two jaws of the electric gripper (stroke 0–30 mm, position or force mode) and the F-Fingers —
//! dynamic aluminium tips hung from the jaws by impulse joints whose t1, t2 and d DoFs are
//! ForceBased spring-dampers.
//!
//! Hand frame (src/pose.rs): z up, fingers down, the jaws close along y, finger 1 on +y. The hand
//! pose is the tool centre point: midway between the fingertips' lower ends at rest.

use super::world::{ANGULAR_SCALE, G_TIP, to_rapier, v3};
use crate::profile::{FingerSection, SafetySection, SheetSection};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// The COBOTTA gripper's stroke, mm between fingertips.
pub const STROKE_MM: f64 = 30.0;
/// Rotation limits of the hand (assumption: COBOTTA-class wrist, well above what a pick needs).
pub const MAX_ROT_SPEED_DEG_S: f64 = 180.0;
pub const MAX_ROT_ACCEL_DEG_S2: f64 = 3000.0;
/// Time constant of set-point tracking, s (one sensor period: the slave mode's lag).
pub const TRACK_TAU_S: f64 = 0.005;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JawMode {
    Position {
        target: f64,
        speed: f64,
    },
    /// Close at `speed` until the squeeze reaches `force`; `reached` once it did.
    Force {
        force: f64,
        speed: f64,
        reached: bool,
    },
    /// Close at `speed` toward `target` (a width-mode grasp, HandMoveA): the sheets set the
    /// squeeze, unless it reaches the gripper's current limit [`WIDTH_MODE_STALL_N`] first, where
    /// the jaws stall (`stalled`).
    Width {
        target: f64,
        speed: f64,
        stalled: bool,
    },
}

/// Squeeze at which a width-mode close stalls, N: DENSO's COBOTTA gripper driver limits the
/// motor current of every move to an effort of 6–20 N (denso_cobotta_ros, gripper_parallel.yaml:
/// min_effort 6.0), so a position move pushes with at least that before it stops short.
pub const WIDTH_MODE_STALL_N: f64 = 6.0;

/// Geometry of one finger in the hand frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerGeom {
    pub tip_half: [f64; 3],
    pub hang: f64,
    pub mass_kg: f64,
    pub friction: f64,
}

impl FingerGeom {
    pub fn new(f: &FingerSection) -> FingerGeom {
        FingerGeom {
            tip_half: [
                f.tip_size_mm[0] / 2.0,
                f.tip_size_mm[1] / 2.0,
                f.tip_size_mm[2] / 2.0,
            ],
            hang: f.tip_hang_mm,
            mass_kg: f.tip_mass_g * 1e-3,
            friction: f.tip_friction,
        }
    }

    /// Height of the sheet (jaw attachment) above the TCP.
    pub fn sheet_z(&self) -> f64 {
        self.hang + self.tip_half[2]
    }

    /// Jaw `i` (0 = finger 1 on +y) relative to the TCP for a fingertip gap `width`.
    pub fn jaw_local(&self, i: usize, width: f64) -> Vector3<f64> {
        let s = if i == 0 { 1.0 } else { -1.0 };
        Vector3::new(0.0, s * (width / 2.0 + self.tip_half[1]), self.sheet_z())
    }
}

/// The hand and its gripper in the world.
#[derive(Debug, Clone)]
pub struct Hand {
    pub geom: FingerGeom,
    pub pos: Vector3<f64>,
    pub rot: UnitQuaternion<f64>,
    pub vel: Vector3<f64>,
    pub angvel: Vector3<f64>,
    pub target_pos: Vector3<f64>,
    pub target_rot: UnitQuaternion<f64>,
    pub width: f64,
    pub jaw_mode: JawMode,
    pub jaws: [RigidBodyHandle; 2],
    pub tips: [RigidBodyHandle; 2],
    pub joints: [ImpulseJointHandle; 2],
    max_speed: f64,
    max_accel: f64,
}

impl Hand {
    /// Build jaws, tips and joints at `pose` with the jaws `width` apart.
    pub fn insert(
        w: &mut PhysicsWorld,
        finger: &FingerSection,
        sheet: &SheetSection,
        safety: &SafetySection,
        pose: &Isometry3<f64>,
        width: f64,
    ) -> Hand {
        let geom = FingerGeom::new(finger);
        let mut jaws = Vec::new();
        let mut tips = Vec::new();
        let mut joints = Vec::new();
        // The tips do not touch each other: at the stroke end they meet without a squeeze.
        let groups = InteractionGroups::new(G_TIP, Group::ALL ^ G_TIP, InteractionTestMode::And);
        for i in 0..2 {
            let jaw_iso = pose * Translation3::from(geom.jaw_local(i, width));
            let jaw = w.insert_body(
                RigidBodyBuilder::kinematic_position_based().pose(to_rapier(&jaw_iso)),
            );
            let tip_iso = jaw_iso * Translation3::new(0.0, 0.0, -geom.hang);
            let [hx, hy, hz] = geom.tip_half;
            let tip = w.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(to_rapier(&tip_iso))
                    .can_sleep(false),
            );
            w.insert_collider(
                ColliderBuilder::cuboid(hx as Real, hy as Real, hz as Real)
                    .mass(geom.mass_kg as Real)
                    .friction(geom.friction as Real)
                    .collision_groups(groups)
                    .build(),
                Some(tip),
            );
            let joint = sheet_joint(sheet, geom.hang);
            joints.push(w.insert_impulse_joint(jaw, tip, joint));
            jaws.push(jaw);
            tips.push(tip);
        }
        Hand {
            geom,
            pos: pose.translation.vector,
            rot: pose.rotation,
            vel: Vector3::zeros(),
            angvel: Vector3::zeros(),
            target_pos: pose.translation.vector,
            target_rot: pose.rotation,
            width,
            jaw_mode: JawMode::Position {
                target: width,
                speed: 0.0,
            },
            jaws: [jaws[0], jaws[1]],
            tips: [tips[0], tips[1]],
            joints: [joints[0], joints[1]],
            max_speed: safety.max_speed_mm_s,
            max_accel: safety.max_accel_mm_s2,
        }
    }

    pub fn iso(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.pos), self.rot)
    }

    pub fn jaw_iso(&self, i: usize) -> Isometry3<f64> {
        self.iso() * Translation3::from(self.geom.jaw_local(i, self.width))
    }

    /// Advance the hand toward its set-point by `dt` within the speed and acceleration limits
    /// (a first-order follower with the slave mode's one-period lag, braking so it never
    /// overshoots), move the jaws per their mode, and queue the kinematic jaw poses.
    pub fn advance(&mut self, w: &mut PhysicsWorld, dt: f64, squeeze_n: f64) {
        // Translation.
        let err = self.target_pos - self.pos;
        let dist = err.norm();
        let v_des = if dist > 1e-9 {
            let speed = (dist / TRACK_TAU_S)
                .min(self.max_speed)
                .min((2.0 * self.max_accel * dist).sqrt());
            err * (speed / dist)
        } else {
            Vector3::zeros()
        };
        let dv = v_des - self.vel;
        let dv_max = self.max_accel * dt;
        self.vel += if dv.norm() > dv_max {
            dv * (dv_max / dv.norm())
        } else {
            dv
        };
        self.pos += self.vel * dt;
        // Rotation, the same way on the angle of the error rotation.
        let rerr = (self.target_rot * self.rot.inverse()).scaled_axis();
        let ang = rerr.norm();
        let (wmax, amax) = (
            MAX_ROT_SPEED_DEG_S.to_radians(),
            MAX_ROT_ACCEL_DEG_S2.to_radians(),
        );
        let w_des = if ang > 1e-12 {
            let s = (ang / TRACK_TAU_S).min(wmax).min((2.0 * amax * ang).sqrt());
            rerr * (s / ang)
        } else {
            Vector3::zeros()
        };
        let dw = w_des - self.angvel;
        let dw_max = amax * dt;
        self.angvel += if dw.norm() > dw_max {
            dw * (dw_max / dw.norm())
        } else {
            dw
        };
        self.rot = UnitQuaternion::from_scaled_axis(self.angvel * dt) * self.rot;
        // Jaws.
        match &mut self.jaw_mode {
            JawMode::Position { target, speed } => {
                let step = *speed * dt;
                let d = *target - self.width;
                self.width += d.clamp(-step, step);
            }
            JawMode::Force {
                force,
                speed,
                reached,
            } => {
                // The force-mode gripper keeps pushing: it closes again if the squeeze fades
                // (a bolt slipped deeper), and stops where the sheet pushes back with `force`.
                let hold = if *reached { 0.6 * *force } else { *force };
                if squeeze_n < hold && self.width > 0.0 {
                    self.width = (self.width - *speed * dt).max(0.0);
                } else {
                    *reached = true;
                }
                if self.width <= 0.0 {
                    *reached = true;
                }
            }
            JawMode::Width {
                target,
                speed,
                stalled,
            } => {
                if squeeze_n >= WIDTH_MODE_STALL_N {
                    *stalled = true;
                }
                if !*stalled {
                    let step = *speed * dt;
                    let d = *target - self.width;
                    self.width += d.clamp(-step, step);
                }
            }
        }
        for i in 0..2 {
            let iso = self.jaw_iso(i);
            if let Some(b) = w.bodies.get_mut(self.jaws[i]) {
                b.set_next_kinematic_position(to_rapier(&iso));
            }
        }
    }

    /// Put the hand, jaws and tips exactly at `pose` with the jaws `width` apart, at rest.
    pub fn teleport(&mut self, w: &mut PhysicsWorld, pose: &Isometry3<f64>, width: f64) {
        self.pos = pose.translation.vector;
        self.rot = pose.rotation;
        self.vel = Vector3::zeros();
        self.angvel = Vector3::zeros();
        self.target_pos = self.pos;
        self.target_rot = self.rot;
        self.width = width;
        self.jaw_mode = JawMode::Position {
            target: width,
            speed: 0.0,
        };
        for i in 0..2 {
            let jaw = self.jaw_iso(i);
            let tip = jaw * Translation3::new(0.0, 0.0, -self.geom.hang);
            if let Some(b) = w.bodies.get_mut(self.jaws[i]) {
                b.set_position(to_rapier(&jaw), true);
                b.set_next_kinematic_position(to_rapier(&jaw));
            }
            if let Some(b) = w.bodies.get_mut(self.tips[i]) {
                b.set_position(to_rapier(&tip), true);
                b.set_linvel(v3(0.0, 0.0, 0.0), true);
                b.set_angvel(v3(0.0, 0.0, 0.0), true);
            }
        }
    }

    pub fn jaws_busy(&self) -> bool {
        match self.jaw_mode {
            JawMode::Position { target, .. } => (target - self.width).abs() > 1e-6,
            JawMode::Force { reached, .. } => !reached,
            JawMode::Width {
                target, stalled, ..
            } => !stalled && (target - self.width).abs() > 1e-6,
        }
    }
}

/// The F-Finger sheet as an impulse joint: LinX, LinY and AngZ locked; AngX (t1), AngY (t2) and
/// LinZ (d) free with ForceBased spring-damper motors at target 0, so the profile's N·m/rad and
/// N/m are physical stiffnesses. Frame 1 is the jaw origin (the sheet), frame 2 the point
/// `hang` above the tip centre.
pub fn sheet_joint(s: &SheetSection, hang: f64) -> GenericJoint {
    let locked = JointAxesMask::LIN_X | JointAxesMask::LIN_Y | JointAxesMask::ANG_Z;
    let a = ANGULAR_SCALE as Real;
    GenericJointBuilder::new(locked)
        .local_anchor1(v3(0.0, 0.0, 0.0))
        .local_anchor2(v3(0.0, 0.0, hang))
        .contacts_enabled(false)
        .motor_model(JointAxis::AngX, MotorModel::ForceBased)
        .motor_model(JointAxis::AngY, MotorModel::ForceBased)
        .motor_model(JointAxis::LinZ, MotorModel::ForceBased)
        .motor_position(
            JointAxis::AngX,
            0.0,
            s.t1_stiffness_nm_per_rad as Real * a,
            s.t1_damping_nms_per_rad as Real * a,
        )
        .motor_position(
            JointAxis::AngY,
            0.0,
            s.t2_stiffness_nm_per_rad as Real * a,
            s.t2_damping_nms_per_rad as Real * a,
        )
        .motor_position(
            JointAxis::LinZ,
            0.0,
            s.d_stiffness_n_per_m as Real,
            s.d_damping_ns_per_m as Real,
        )
        .build()
}
