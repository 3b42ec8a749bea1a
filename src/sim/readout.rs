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

/// The squeeze each jaw exerts, N, as the gripper's force loop sees it: the sheet's restoring
/// torque k·t1 over the lever to the tip centre, counted only when the tip is pushed outward.
pub fn squeeze_n(defl: [Deflection; 2], hand: &Hand) -> f64 {
    let lever_m = hand.geom.hang * 1e-3;
    let out1 = defl[0].t1_deg.max(0.0).to_radians();
    let out2 = (-defl[1].t1_deg).max(0.0).to_radians();
    hand.t1_stiffness * 0.5 * (out1 + out2) / lever_m
}
