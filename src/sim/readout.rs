//! From joint deflection to what a TK-01 reports. The relative rotation of the tip against its
//! jaw gives t1 = 2·asin(q.x) (about hand x: positive swings the tip toward +y) and
//! t2 = −2·asin(q.y) (a right-handed turn about hand y swings the tip bottom toward −x, and the
//! sensor convention wants +x positive). d is the tip pushed up along the jaw's z.

use super::hand::Hand;
use super::world::{GRAVITY_MM_S2, from_rapier};
use crate::sensor::Deflection;
use nalgebra::Translation3;
use rapier3d::prelude::*;

/// The deflection of finger `i` (0 = finger 1).
pub fn deflection(w: &PhysicsWorld, hand: &Hand, i: usize, d_stiffness_n_per_m: f64) -> Deflection {
    let jaw = from_rapier(w.bodies[hand.jaws[i]].position());
    let tip = from_rapier(w.bodies[hand.tips[i]].position());
    let anchor = tip * Translation3::new(0.0, 0.0, hand.geom.hang);
    let rel = jaw.inverse() * anchor;
    let mut q = rel.rotation.into_inner();
    if q.w < 0.0 {
        q = -q;
    }
    let t1 = 2.0 * q.i.clamp(-1.0, 1.0).asin();
    let t2 = -2.0 * q.j.clamp(-1.0, 1.0).asin();
    // The unloaded tip sags m·g/k under gravity; that sag is the rest position.
    let sag = hand.geom.mass_kg * GRAVITY_MM_S2 / d_stiffness_n_per_m.max(1e-9);
    Deflection {
        t1_deg: t1.to_degrees(),
        t2_deg: t2.to_degrees(),
        depression_mm: rel.translation.vector.z + sag,
    }
}

/// The squeeze the gripper's force loop feels, N (mean of both jaws): the force each jaw puts
/// through its sheet along the grasp direction, read from the locked LinY row of the joint (an
/// impulse per solver substep). Positive when the jaws push inward — on a bolt, or against tips
/// whose ends are held by friction.
pub fn squeeze_n(w: &PhysicsWorld, hand: &Hand) -> f64 {
    let p = &w.integration_parameters;
    let dt_sub = p.dt as f64 / p.num_solver_iterations.max(1) as f64;
    if dt_sub <= 0.0 {
        return 0.0;
    }
    let f: f64 = (0..2)
        .map(|i| {
            let s = if i == 0 { 1.0 } else { -1.0 };
            let imp = w
                .impulse_joints
                .get(hand.joints[i])
                .map_or(0.0, |j| j.impulses[1] as f64);
            // kg·mm/s per substep → mN → N.
            s * imp / dt_sub * 1e-3
        })
        .sum();
    0.5 * f
}
