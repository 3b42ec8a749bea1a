//! The bin of bolts: dropped from seeded random poses, settled once per world, and cached
//! in-process so every task (on any thread) starts from the same bit-identical pile.

use super::bolt::BoltShape;
use super::world::{self, add_static_geometry, in_bin, new_world, vec_from};
use crate::profile::{BinSection, ObjectSection, SimRigSection};
use crate::rng::Rng;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use rapier3d::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Settling ends when no bolt moves faster than this (mm/s) …
pub const SETTLE_SPEED_MM_S: f64 = 2.0;
/// … and no bolt turns faster than this (rad/s).
pub const SETTLE_ANGVEL: f64 = 0.2;
/// Give up settling after this much simulated time (the pile is then used as it is).
pub const SETTLE_MAX_S: f64 = 4.0;
/// Settle with a coarser substep than the grasp needs: nothing is held yet.
const SETTLE_DT_S: f64 = 2.5e-3;
const SETTLE_SUBSTEPS: u32 = 4;

/// Everything needed to rebuild the settled world (rapier's sets are all `Clone`).
#[derive(Clone)]
pub struct Snapshot {
    pub islands: IslandManager,
    pub broad_phase: BroadPhaseBvh,
    pub narrow_phase: NarrowPhase,
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    pub impulse_joints: ImpulseJointSet,
    pub multibody_joints: MultibodyJointSet,
    pub bolts: Vec<RigidBodyHandle>,
    pub stats: SettleStats,
}

/// How the settle went (reported by `ffpick bench` and checked by tests).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SettleStats {
    pub bolts: usize,
    /// Simulated seconds until the pile came to rest.
    pub settle_s: f64,
    /// Fastest bolt at the end, mm/s.
    pub max_speed_mm_s: f64,
    /// Bolts outside the source bin at the end.
    pub outside_bin: usize,
    pub converged: bool,
}

impl Snapshot {
    /// A live world from the snapshot, with the profile's step settings and a fresh pipeline.
    pub fn to_world(&self, sim: &SimRigSection) -> PhysicsWorld {
        let mut w = new_world(sim);
        w.islands = self.islands.clone();
        w.broad_phase = self.broad_phase.clone();
        w.narrow_phase = self.narrow_phase.clone();
        w.bodies = self.bodies.clone();
        w.colliders = self.colliders.clone();
        w.impulse_joints = self.impulse_joints.clone();
        w.multibody_joints = self.multibody_joints.clone();
        w
    }
}

/// The inputs that determine a pile: part, bins, seed, count, damping.
pub fn pile_key(object: &ObjectSection, bins: [&BinSection; 2], sim: &SimRigSection) -> u64 {
    let text = format!(
        "{object:?}|{:?}|{:?}|{}|{}|{:e}",
        bins[0], bins[1], sim.seed, sim.bolts, sim.bolt_angular_damping
    );
    crate::hashing::fnv1a(text.as_bytes())
}

type Cache = Mutex<HashMap<u64, Arc<OnceLock<Arc<Snapshot>>>>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The settled pile for these inputs: settled on first use, then shared by every caller.
/// Threads asking for the same pile wait for the one that settles it.
pub fn settled(
    object: &ObjectSection,
    bins: [&BinSection; 2],
    sim: &SimRigSection,
) -> Arc<Snapshot> {
    let key = pile_key(object, bins, sim);
    let cell = {
        let mut map = crate::sync::lock(cache());
        map.entry(key).or_default().clone()
    };
    cell.get_or_init(|| Arc::new(settle(object, bins, sim)))
        .clone()
}

/// A uniformly random rotation (Shoemake).
fn random_rotation(rng: &mut Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3) = (rng.uniform(), rng.uniform(), rng.uniform());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(Quaternion::new(
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    ))
}

/// Drop `sim.bolts` bolts into the source bin from seeded poses on a jittered grid and step
/// until they rest. Uncached: use [`settled`].
pub fn settle(object: &ObjectSection, bins: [&BinSection; 2], sim: &SimRigSection) -> Snapshot {
    let mut w = new_world(sim);
    w.integration_parameters = world::integration_parameters(SETTLE_DT_S, SETTLE_SUBSTEPS);
    add_static_geometry(&mut w, bins);
    let shape = BoltShape::new(object);
    let bin = bins[0];
    let mut rng = Rng::new(Rng::derive(sim.seed, 0x5e771e));
    // Cells big enough for a bolt in any orientation, layered upward.
    let cell = 2.0 * shape.reach() * 0.75;
    let [sx, sy, _] = bin.size_mm;
    let nx = ((sx - 4.0) / cell).floor().max(1.0) as usize;
    let ny = ((sy - 4.0) / cell).floor().max(1.0) as usize;
    let bin_iso = world::from_rapier(&world::bin_pose(bin));
    let mut bolts = Vec::with_capacity(sim.bolts as usize);
    for i in 0..sim.bolts as usize {
        let layer = i / (nx * ny);
        let ix = i % nx;
        let iy = (i / nx) % ny;
        let jitter = cell * 0.15;
        let x = (ix as f64 + 0.5) * (sx - 4.0) / nx as f64 - (sx - 4.0) / 2.0
            + rng.range(-jitter, jitter);
        let y = (iy as f64 + 0.5) * (sy - 4.0) / ny as f64 - (sy - 4.0) / 2.0
            + rng.range(-jitter, jitter);
        let z = shape.reach() + 2.0 + layer as f64 * cell;
        let local = Isometry3::from_parts(Translation3::new(x, y, z), random_rotation(&mut rng));
        let pose = world::to_rapier(&(bin_iso * local));
        bolts.push(shape.insert(&mut w, pose, sim.bolt_angular_damping));
    }
    let dt = SETTLE_DT_S;
    let mut t = 0.0;
    let mut converged = false;
    let mut quiet_for = 0.0;
    let mut max_speed = 0.0;
    while t < SETTLE_MAX_S {
        w.step();
        t += dt;
        let (v, a) = fastest(&w, &bolts);
        max_speed = v;
        if v < SETTLE_SPEED_MM_S && a < SETTLE_ANGVEL {
            quiet_for += dt;
        } else {
            quiet_for = 0.0;
        }
        // Quiet for 50 ms: rest, not a bolt at the top of a bounce.
        if t > 0.2 && quiet_for >= 0.05 {
            converged = true;
            break;
        }
    }
    // Let the resting pile fall asleep (rapier's own sleep, so islands stay consistent).
    let mut extra = 0.0;
    while extra < 1.0 && bolts.iter().any(|&h| !w.bodies[h].is_sleeping()) {
        w.step();
        extra += dt;
    }
    t += extra;
    let outside_bin = bolts
        .iter()
        .filter(|&&h| !in_bin(bin, vec_from(w.bodies[h].translation()), 30.0))
        .count();
    tracing::debug!(bolts = bolts.len(), t, converged, max_speed, "pile settled");
    Snapshot {
        islands: w.islands.clone(),
        broad_phase: w.broad_phase.clone(),
        narrow_phase: w.narrow_phase.clone(),
        bodies: w.bodies.clone(),
        colliders: w.colliders.clone(),
        impulse_joints: w.impulse_joints.clone(),
        multibody_joints: w.multibody_joints.clone(),
        bolts,
        stats: SettleStats {
            bolts: sim.bolts as usize,
            settle_s: t,
            max_speed_mm_s: max_speed,
            outside_bin,
            converged,
        },
    }
}

/// Fastest linear (mm/s) and angular (rad/s) speed among `bolts`.
pub fn fastest(w: &PhysicsWorld, bolts: &[RigidBodyHandle]) -> (f64, f64) {
    bolts.iter().fold((0.0f64, 0.0f64), |(v, a), &h| {
        let b = &w.bodies[h];
        (
            v.max(b.linvel().length() as f64),
            a.max(b.angvel().length() as f64),
        )
    })
}
