//! The physics world in millimetres: solver settings measured for mm-scale grasps, the table and
//! the two bins as static geometry, and conversions between the crate's f64 poses and rapier's
//! f32 glam types.
//!
//! Units: 1 length unit = 1 mm, masses in kg, so forces are in mN (kg·mm/s²) and torques in
//! µN·m. Linear stiffness in N/m and damping in N·s/m are the same numbers in these units; angular
//! ones (N·m/rad) are multiplied by [`ANGULAR_SCALE`].

use crate::profile::{BinSection, SimRigSection};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// N·m → kg·mm²/s².
pub const ANGULAR_SCALE: f64 = 1e6;
/// Gravity, mm/s².
pub const GRAVITY_MM_S2: f64 = 9810.0;
/// rapier's length unit: 1 cm, so its tolerances suit the object, not a metre.
pub const LENGTH_UNIT: f64 = 10.0;
/// Thickness of bin walls, mm (assumption: thin sheet-metal bins).
pub const WALL_MM: f64 = 3.0;

/// Internal PGS iterations (the default 1 lets a held bolt creep 1.5–4.4 mm). Measured here: a
/// coarser solve in any phase is not free either — at a 0.625 ms substep, or with 1 PGS
/// iteration, a fingertip pressed on the floor slides instead of sticking and reads a spurious
/// t1, so the substep stays ≤ 0.25 ms throughout (`rig.sim.dt_ms` / `rig.sim.substeps`).
pub const PGS_ITERATIONS: usize = 4;

/// Collision groups: static geometry, bolts, fingertips.
pub const G_STATIC: Group = Group::GROUP_1;
pub const G_BOLT: Group = Group::GROUP_2;
pub const G_TIP: Group = Group::GROUP_3;

/// Solver settings that held every single-bolt grasp in the measurements of
/// `/work/shared/notes/rapier-grasp.md`: stiff contacts (1000 Hz, ζ 1) so the finger squeeze does
/// not turn into penetration, 4 internal PGS iterations against creep, no contact recycling.
pub fn integration_parameters(dt_s: f64, substeps: u32) -> IntegrationParameters {
    IntegrationParameters {
        dt: dt_s as Real,
        num_solver_iterations: substeps.max(1) as usize,
        num_internal_pgs_iterations: PGS_ITERATIONS,
        contact_softness: SpringCoefficients::new(1000.0, 1.0),
        static_contact_softness: SpringCoefficients::new(1000.0, 1.0),
        contact_recycling: false,
        friction_model: FrictionModel::Simplified,
        length_unit: LENGTH_UNIT as Real,
        ..IntegrationParameters::default()
    }
}

/// An empty world with gravity along −z.
pub fn new_world(sim: &SimRigSection) -> PhysicsWorld {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::new(0.0, 0.0, -GRAVITY_MM_S2 as Real);
    w.integration_parameters = integration_parameters(sim.dt_ms * 1e-3, sim.substeps);
    w
}

/// The table top (at the lower bin floor, `center_mm[2]`: z = 0 in the shipped profiles) and the
/// walls of both bins. The bins stand on the table: their floor is its top.
pub fn add_static_geometry(w: &mut PhysicsWorld, bins: [&BinSection; 2]) {
    let groups = InteractionGroups::new(G_STATIC, Group::ALL, InteractionTestMode::And);
    let cx = (bins[0].center_mm[0] + bins[1].center_mm[0]) / 2.0;
    let cy = (bins[0].center_mm[1] + bins[1].center_mm[1]) / 2.0;
    let top = bins[0].center_mm[2].min(bins[1].center_mm[2]);
    let table = w.insert_body(RigidBodyBuilder::fixed().translation(v3(cx, cy, top - 5.0)));
    let c = ColliderBuilder::cuboid(500.0, 500.0, 5.0)
        .friction(0.5)
        .collision_groups(groups)
        .build();
    w.insert_collider(c, Some(table));
    for bin in bins {
        let body = w.insert_body(RigidBodyBuilder::fixed().pose(bin_pose(bin)));
        let [sx, sy, h] = bin.size_mm;
        let t = WALL_MM;
        // Walls outside the inner size, standing on the table.
        let walls = [
            ((sx / 2.0 + t / 2.0, 0.0), (t / 2.0, sy / 2.0 + t)),
            ((-(sx / 2.0 + t / 2.0), 0.0), (t / 2.0, sy / 2.0 + t)),
            ((0.0, sy / 2.0 + t / 2.0), (sx / 2.0 + t, t / 2.0)),
            ((0.0, -(sy / 2.0 + t / 2.0)), (sx / 2.0 + t, t / 2.0)),
        ];
        for ((x, y), (hx, hy)) in walls {
            let c = ColliderBuilder::cuboid(hx as Real, hy as Real, (h / 2.0) as Real)
                .translation(v3(x, y, h / 2.0))
                .friction(0.5)
                .collision_groups(groups)
                .build();
            w.insert_collider(c, Some(body));
        }
    }
}

/// Floor-centre pose of a bin in the base frame.
pub fn bin_pose(bin: &BinSection) -> rapier3d::math::Pose {
    let [x, y, z] = bin.center_mm;
    to_rapier(&Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, bin.yaw_deg.to_radians()),
    ))
}

/// Is a base-frame point inside a bin (footprint, below the rim plus `above_mm`)?
pub fn in_bin(bin: &BinSection, p: Vector3<f64>, above_mm: f64) -> bool {
    let [x, y, z] = bin.center_mm;
    let local = UnitQuaternion::from_euler_angles(0.0, 0.0, -bin.yaw_deg.to_radians())
        * (p - Vector3::new(x, y, z));
    let [sx, sy, h] = bin.size_mm;
    local.x.abs() <= sx / 2.0
        && local.y.abs() <= sy / 2.0
        && local.z >= -1.0
        && local.z <= h + above_mm
}

pub fn v3(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as Real, y as Real, z as Real)
}

pub fn to_rapier(iso: &Isometry3<f64>) -> rapier3d::math::Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.into_inner();
    rapier3d::math::Pose::from_parts(
        v3(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
    )
}

pub fn from_rapier(p: &rapier3d::math::Pose) -> Isometry3<f64> {
    let t = p.translation;
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q.w as f64, q.x as f64, q.y as f64, q.z as f64,
        )),
    )
}

pub fn vec_from(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}
