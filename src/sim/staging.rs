//! Staged grasps for dataset capture: like a technician placing bolts by hand, 0, 1 or 2 bolts
//! are put between the open fingers in one of the paper's four poses (Fig. 8) with the hand in
//! free space, and the gripper closes on them with the profile's force.
//!
//! A technician's hand is not a jig, and blind picks do not grip bolts at one height: measured
//! with `tests/sim_pick_grasps.rs` (M6, blind picks that survived the move-and-stop), the tips
//! touched held bolts at mean heights of 0.2–9.1 mm above their lower edges (12 picks, median
//! 2.2 mm: the tips stop on the pile and catch bolts near the edge), up to 4.2 mm off the tip
//! centre along x and tilted far out of the paper's ideal poses, while the nominal staged poses
//! touched at 4.9–16.6 mm.
//! So each staged sample draws, from its task seed, a [`Jitter`]: the arrangement is lowered
//! until its grasped section sits anywhere from the nominal height down to [`LOW_MM`] above the
//! edge, shifted along x, and turned a little about z and y around that section.

use super::SimRig;
use super::bolt::BoltShape;
use super::hand::STROKE_MM;
use super::world::to_rapier;
use crate::rig::{GraspPose, Gripper, RigError};
use crate::rng::Rng;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rapier3d::prelude::*;

/// Clearance between the placed bolts and each open fingertip, mm.
const CLEARANCE_MM: f64 = 1.5;
/// Height of the grasped section above the fingertips' lower ends, mm.
const LIFT_MM: f64 = 1.5;
/// Lowest staged height of the grasped section above the tips' lower ends, mm (picks held
/// bolts whose contacts were at 0.2 mm on average; below the edge a squeeze pushes them out).
pub const LOW_MM: f64 = 0.5;
/// Largest x shift of a single staged bolt as a fraction of the tip's half width (picks: up to
/// 3.4 mm of 5 mm); two bolts shift a fifth of that so both stay on the tips.
const SHIFT_FRACTION: f64 = 0.6;
/// Largest turn about hand z (yaw) and hand y (tilt), degrees: a hand-placed bolt is not
/// square to the tips (picks were far more skewed; more than this does not stay in the pose).
const YAW_DEG: f64 = 10.0;
const TILT_DEG: f64 = 10.0;
/// Longest wait for the jaws to reach the grasp force, s.
const CLOSE_TIMEOUT_S: f64 = 3.0;
/// The technician lets go gently: gravity on the staged bolts ramps up over this time, s …
const RELEASE_RAMP_S: f64 = 0.3;
/// … and the grasp then rests this long before the hand-over, s.
const RELEASE_REST_S: f64 = 0.3;

/// Body pose of one bolt in the hand frame (TCP origin) and the width it occupies along y.
pub fn placement(shape: &BoltShape, pose: GraspPose) -> (Isometry3<f64>, f64) {
    let s = shape.head_circumradius();
    let horizontal = UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0);
    match pose {
        // Axis along hand x, head between the tips, flats facing the tips, shaft toward +x.
        GraspPose::HeadHorizontal => (
            Isometry3::from_parts(
                Translation3::new(shape.head_h / 2.0, 0.0, s + LIFT_MM),
                horizontal,
            ),
            shape.head_af,
        ),
        // Head up between the tips, shaft hanging below them.
        GraspPose::HeadVertical => (
            Isometry3::from_parts(
                Translation3::new(0.0, 0.0, LIFT_MM),
                UnitQuaternion::identity(),
            ),
            shape.head_af,
        ),
        // Axis along hand x, the shaft's middle between the tips, head outside them at −x.
        GraspPose::ShaftHorizontal => (
            Isometry3::from_parts(
                Translation3::new(-shape.shaft_len / 2.0, 0.0, s + LIFT_MM),
                horizontal,
            ),
            2.0 * shape.shaft_r,
        ),
        // Head down below the tips, the shaft pointing up between them.
        GraspPose::ShaftVertical => (
            Isometry3::from_parts(
                Translation3::new(0.0, 0.0, -LIFT_MM),
                UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
            ),
            2.0 * shape.shaft_r,
        ),
    }
}

/// Height above the tips' lower ends of the section the tips grip in the nominal placement, mm.
pub fn section_height(shape: &BoltShape, pose: GraspPose) -> f64 {
    match pose {
        GraspPose::HeadHorizontal | GraspPose::ShaftHorizontal => {
            shape.head_circumradius() + LIFT_MM
        }
        GraspPose::HeadVertical => LIFT_MM + shape.head_h / 2.0,
        // The shaft stands up from below the tips: they grip its upper end.
        GraspPose::ShaftVertical => shape.shaft_len - LIFT_MM,
    }
}

/// How one staged sample departs from the nominal placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jitter {
    /// Lowered by, mm (0 = nominal height, at most down to [`LOW_MM`]).
    pub drop_mm: f64,
    /// Shift along hand x, mm.
    pub dx_mm: f64,
    pub yaw_deg: f64,
    pub tilt_deg: f64,
}

impl Jitter {
    pub const NONE: Jitter = Jitter {
        drop_mm: 0.0,
        dx_mm: 0.0,
        yaw_deg: 0.0,
        tilt_deg: 0.0,
    };

    /// The seeded draw of one staged sample (uniform over each range).
    pub fn draw(
        seed: u64,
        shape: &BoltShape,
        count: u32,
        pose: GraspPose,
        tip_half_x: f64,
    ) -> Jitter {
        let mut r = Rng::new(Rng::derive(seed, 0x57a9_e0ff));
        // Two bolts are lowered and turned at most a quarter as far: a pair squeezes out of
        // the tips sooner (seen: two vertical M6 shafts dropped at half the range).
        let reach = if count > 1 { 0.25 } else { 1.0 };
        let depth = reach * (section_height(shape, pose) - LOW_MM).max(0.0);
        let shift = SHIFT_FRACTION * tip_half_x * if count > 1 { 0.2 } else { 1.0 };
        Jitter {
            // Uniform over the whole range (a density skewed low like the picks', median 2.2 mm,
            // was tried: same in-pipeline result, M6 staged test 87 % instead of 93 %).
            drop_mm: r.range(0.0, depth),
            dx_mm: r.range(-shift, shift),
            yaw_deg: reach * r.range(-YAW_DEG, YAW_DEG),
            tilt_deg: reach * r.range(-TILT_DEG, TILT_DEG),
        }
    }

    /// The hand-frame transform applied to the whole arrangement: turn about the grasped
    /// section, then shift and lower.
    pub fn transform(&self, shape: &BoltShape, pose: GraspPose) -> Isometry3<f64> {
        let c = Translation3::new(0.0, 0.0, section_height(shape, pose));
        let turn = UnitQuaternion::from_euler_angles(
            0.0,
            self.tilt_deg.to_radians(),
            self.yaw_deg.to_radians(),
        );
        Translation3::new(self.dx_mm, 0.0, -self.drop_mm) * c * turn * c.inverse()
    }

    /// Extra jaw opening the yaw needs, mm: a turned bolt spans more of the gap across the tips.
    pub fn extra_width(&self, tip_half_x: f64) -> f64 {
        2.0 * tip_half_x * self.yaw_deg.to_radians().sin().abs()
    }
}

/// Where staging happens: in free space between the bins, high enough to clear them, with room
/// for the move-and-stop along hand x inside the workspace.
pub fn staging_pose(rig: &SimRig) -> Isometry3<f64> {
    let (lo, hi) = (rig.safety.workspace_min_mm, rig.safety.workspace_max_mm);
    let x = rig.bins[0].center_mm[0]
        .min(hi[0] - rig.move_distance_mm - 20.0)
        .max(lo[0] + 20.0);
    let y = (rig.bins[0].center_mm[1] + rig.bins[1].center_mm[1]) / 2.0;
    let z = (rig.bins[0].center_mm[2] + 120.0).min(hi[2] - 20.0);
    Isometry3::translation(x, y, z)
}

/// Body poses of `count` bolts in the hand frame and the gap they fill along y. Two bolts sit
/// side by side along the grasp direction; where their heads would collide (shaft grasps) the
/// second one is turned end for end (horizontal) or the pair is spaced by the heads (vertical).
/// Small heads held vertically go side by side along x instead, both touching both tips, when
/// their flats still lie on the tips (`tip_half_x`): two in series along y buckle out of the
/// squeeze (measured: two M3 heads dropped).
pub fn arrangement(
    shape: &BoltShape,
    count: u32,
    pose: GraspPose,
    tip_half_x: f64,
) -> (Vec<Isometry3<f64>>, f64) {
    let (one, span) = placement(shape, pose);
    let at = |y: f64, x: f64| Isometry3::translation(x, y, 0.0);
    match count {
        0 => (Vec::new(), 0.0),
        1 => (vec![one], span),
        _ => match pose {
            GraspPose::HeadVertical if 1.5 * shape.head_circumradius() + 0.1 <= tip_half_x => {
                let d = shape.head_circumradius() + 0.1;
                (vec![at(0.0, -d) * one, at(0.0, d) * one], span)
            }
            GraspPose::HeadHorizontal | GraspPose::HeadVertical => {
                let d = span / 2.0 + 0.1;
                (vec![at(-d, 0.0) * one, at(d, 0.0) * one], 2.0 * d + span)
            }
            GraspPose::ShaftHorizontal => {
                let d = span / 2.0 + 0.1;
                let flipped = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI);
                // Heads at opposite ends, each pushed 1 mm clear of the other's shaft end.
                (
                    vec![
                        at(-d, -1.0) * one,
                        Isometry3::from_parts(Translation3::new(1.0, d, 0.0), flipped) * one,
                    ],
                    2.0 * d + span,
                )
            }
            GraspPose::ShaftVertical => {
                // The heads below the tips touch; the shafts stand a head apart.
                let d = shape.head_af / 2.0 + 0.1;
                (vec![at(-d, 0.0) * one, at(d, 0.0) * one], 2.0 * d + span)
            }
        },
    }
}

/// Stage with the seeded [`Jitter`] of the task (what `Rig::stage_grasp` and capture use).
pub fn stage(rig: &mut SimRig, count: u32, pose: GraspPose) -> Result<(), RigError> {
    let shape = BoltShape::new(&rig.object);
    let jitter = Jitter::draw(
        rig.task_seed(),
        &shape,
        count,
        pose,
        rig.finger.tip_size_mm[0] / 2.0,
    );
    stage_with(rig, count, pose, jitter)
}

/// Stage exactly in the paper's nominal pose (physics tests that compare poses and bolts).
pub fn stage_nominal(rig: &mut SimRig, count: u32, pose: GraspPose) -> Result<(), RigError> {
    stage_with(rig, count, pose, Jitter::NONE)
}

fn stage_with(
    rig: &mut SimRig,
    count: u32,
    pose: GraspPose,
    jitter: Jitter,
) -> Result<(), RigError> {
    if count > 2 {
        return Err(RigError::Refused(format!(
            "staged grasps hold 0, 1 or 2 bolts, not {count}"
        )));
    }
    let shape = BoltShape::new(&rig.object);
    let tip_half_x = rig.finger.tip_size_mm[0] / 2.0;
    let (locals, span) = arrangement(&shape, count, pose, tip_half_x);
    let moved = jitter.transform(&shape, pose);
    let width = (span + jitter.extra_width(tip_half_x) + 2.0 * CLEARANCE_MM).min(STROKE_MM);
    let hand_iso = staging_pose(rig);
    let damping = rig.sim.bolt_angular_damping;
    {
        let (w, hand) = rig.world_and_hand();
        hand.teleport(w, &hand_iso, width);
    }
    let mut staged = Vec::new();
    for local in &locals {
        let iso = hand_iso * moved * local;
        let h = shape.insert(rig.world_mut(), to_rapier(&iso), damping);
        // Held by the technician until the fingers have them.
        if let Some(b) = rig.world_mut().bodies.get_mut(h) {
            b.set_gravity_scale(0.0, true);
        }
        staged.push(h);
    }
    rig.add_bolts(&staged);
    rig.grip(rig.grasp.close_force_n, rig.grasp.close_speed_mm_s)?;
    let max_periods = (CLOSE_TIMEOUT_S / rig.period_s).ceil() as u32;
    for _ in 0..max_periods {
        rig.step_period();
        if !rig.jaws_busy() {
            break;
        }
    }
    // A smooth (half-cosine) ramp, slow against the finger's ringing, so letting go does not
    // start the oscillation the move-and-stop is meant to excite.
    let ramp = (RELEASE_RAMP_S / rig.period_s).round().max(1.0) as u32;
    for k in 1..=ramp {
        let g = 0.5 - 0.5 * (std::f64::consts::PI * k as f64 / ramp as f64).cos();
        for &h in &staged {
            if let Some(b) = rig.world_mut().bodies.get_mut(h) {
                b.set_gravity_scale(g as Real, true);
            }
        }
        rig.step_period();
    }
    let rest = (RELEASE_REST_S / rig.period_s).round() as u32;
    for _ in 0..rest {
        rig.step_period();
    }
    Ok(())
}

/// A known weight of `mass_g` hung between the tips (the technician's N bolts in a tray for
/// `ffpick identify`): half its weight pulls each tip down from now on; 0 takes it off. The
/// weighing only needs the force on the `d` springs, not how the bolts sit.
pub fn hang_weight(rig: &mut SimRig, mass_g: f64) {
    let (w, hand) = rig.world_and_hand();
    let f = mass_g * 1e-3 * super::world::GRAVITY_MM_S2 / 2.0;
    for tip in hand.tips {
        if let Some(b) = w.bodies.get_mut(tip) {
            b.reset_forces(true);
            if mass_g > 0.0 {
                b.add_force(super::world::v3(0.0, 0.0, -f), true);
            }
        }
    }
}

/// Length of the gauge block along x, mm: shorter than a fingertip is wide.
const GAUGE_X_MM: f64 = 6.0;

/// A gauge block `width_mm` wide and `height_mm` high held fixed between the open tips, centred
/// on them (the technician's gauge for the t1 squeeze of `ffpick identify`); returns its body.
/// A squeezed tip tilts, so it bears on the gauge's upper edge.
pub fn place_gauge(rig: &mut SimRig, width_mm: f64, height_mm: f64) -> RigidBodyHandle {
    let (w, hand) = rig.world_and_hand();
    let centre = hand.iso() * Translation3::new(0.0, 0.0, hand.geom.tip_half[2]);
    let groups =
        InteractionGroups::new(super::world::G_STATIC, Group::ALL, InteractionTestMode::And);
    let body = w.insert_body(RigidBodyBuilder::fixed().pose(to_rapier(&centre)));
    w.insert_collider(
        ColliderBuilder::cuboid(
            (GAUGE_X_MM / 2.0) as Real,
            (width_mm / 2.0) as Real,
            (height_mm / 2.0) as Real,
        )
        .friction(0.6)
        .collision_groups(groups)
        .build(),
        Some(body),
    );
    body
}
