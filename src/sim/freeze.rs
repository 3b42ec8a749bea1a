//! Speed: resting pile bolts away from the hand are turned into fixed bodies, so touching the
//! pile wakes only the bolts near the fingertips instead of the whole connected pile (rapier
//! wakes a pile as one island). A bolt is frozen only when it is at rest and farther than
//! [`margin_mm`] from the fingertips' box; it thaws as soon as that box comes near. The
//! approximation: bolts more than about a bolt radius from the fingertips act as rigid support
//! while the hand is elsewhere; anything the tips push, and what it rests on nearby, is dynamic.

use super::hand::Hand;
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::prelude::*;

/// A bolt at rest: slower than this (mm/s) …
const REST_SPEED_MM_S: f32 = 1.0;
/// … and turning slower than this (rad/s).
const REST_ANGVEL: f32 = 0.1;

/// Gap between a bolt's box and the fingertips' box within which the bolt stays dynamic: half a
/// head (a bolt radius), at least 3 mm. A speed/fidelity trade-off, measured on 60 M6 with
/// `examples/sim_speed.rs`: margin 3 / 6 / 10 mm ran a full task at ≈ 29 / 19 / 15× real time.
pub fn margin_mm(head_diameter_mm: f64) -> f64 {
    (0.5 * head_diameter_mm).max(3.0)
}

/// The box around both fingertips (and the gap between them).
fn hand_box(w: &PhysicsWorld, hand: &Hand) -> Option<Aabb> {
    let mut bb: Option<Aabb> = None;
    for &t in &hand.tips {
        for &c in w.bodies.get(t)?.colliders() {
            let a = w.colliders.get(c)?.compute_aabb();
            bb = Some(match bb {
                Some(b) => b.merged(&a),
                None => a,
            });
        }
    }
    bb
}

fn body_box(w: &PhysicsWorld, h: RigidBodyHandle) -> Option<Aabb> {
    let mut bb: Option<Aabb> = None;
    for &c in w.bodies.get(h)?.colliders() {
        let a = w.colliders.get(c)?.compute_aabb();
        bb = Some(match bb {
            Some(b) => b.merged(&a),
            None => a,
        });
    }
    bb
}

/// Freeze or thaw each of `bolts` for the hand's current place.
pub fn update(w: &mut PhysicsWorld, hand: &Hand, bolts: &[RigidBodyHandle], margin: f64) {
    let Some(zone) = hand_box(w, hand).map(|b| b.loosened(margin as Real)) else {
        return;
    };
    for &h in bolts {
        let Some(bb) = body_box(w, h) else { continue };
        let near = bb.intersects(&zone);
        let Some(b) = w.bodies.get_mut(h) else {
            continue;
        };
        if b.is_fixed() {
            if near {
                b.set_body_type(RigidBodyType::Dynamic, true);
            }
        } else if !near {
            let resting = b.is_sleeping()
                || (b.linvel().length() < REST_SPEED_MM_S && b.angvel().length() < REST_ANGVEL);
            if resting {
                b.set_body_type(RigidBodyType::Fixed, false);
            }
        }
    }
}
