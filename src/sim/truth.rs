//! Ground truth for scoring (never shown to the pipeline): which bolts hang between the
//! fingertips, which lie in the output bin, which were dropped outside both bins.

use super::SimRig;
use super::bolt::BoltShape;
use super::world::{G_STATIC, from_rapier, in_bin, vec_from};
use crate::rig::{BetweenTips, GroundTruth};
use rapier3d::prelude::*;
use std::collections::{HashMap, HashSet};

/// Bolts held now: near the fingertips, connected to a tip through contacts, and touching
/// nothing else (no static geometry, no bolt outside the grasp).
pub fn held_bolts(rig: &SimRig) -> Vec<RigidBodyHandle> {
    let w = rig.world();
    let hand = rig.hand();
    let shape = BoltShape::new(&rig.object);
    let reach = shape.reach();
    let inv = hand.iso().inverse();
    let g = hand.geom;
    let near: HashSet<RigidBodyHandle> = rig
        .bolt_handles()
        .iter()
        .copied()
        .filter(|&h| {
            let p = inv * nalgebra::Point3::from(vec_from(w.bodies[h].translation()));
            p.x.abs() <= g.tip_half[0] + reach
                && p.y.abs() <= hand.width / 2.0 + 2.0 * g.tip_half[1] + reach
                && p.z >= -reach
                && p.z <= g.sheet_z() + reach
        })
        .collect();
    let tips: HashSet<RigidBodyHandle> = hand.tips.iter().copied().collect();
    let mut links: HashMap<RigidBodyHandle, Vec<RigidBodyHandle>> = HashMap::new();
    let mut grounded: HashSet<RigidBodyHandle> = HashSet::new();
    for pair in w.narrow_phase.contact_pairs() {
        if !pair.has_any_active_contact() {
            continue;
        }
        let (Some(c1), Some(c2)) = (
            w.colliders.get(pair.collider1),
            w.colliders.get(pair.collider2),
        ) else {
            continue;
        };
        let (Some(b1), Some(b2)) = (c1.parent(), c2.parent()) else {
            continue;
        };
        let static1 = c1.collision_groups().memberships.contains(G_STATIC);
        let static2 = c2.collision_groups().memberships.contains(G_STATIC);
        if static1 {
            grounded.insert(b2);
        }
        if static2 {
            grounded.insert(b1);
        }
        links.entry(b1).or_default().push(b2);
        links.entry(b2).or_default().push(b1);
    }
    // Bolts reachable from a tip through bolt–bolt contacts among the near bolts.
    let mut held: Vec<RigidBodyHandle> = Vec::new();
    let mut seen: HashSet<RigidBodyHandle> = HashSet::new();
    let mut stack: Vec<RigidBodyHandle> = tips
        .iter()
        .flat_map(|t| links.get(t).cloned().unwrap_or_default())
        .collect();
    while let Some(b) = stack.pop() {
        if tips.contains(&b) || !near.contains(&b) || !seen.insert(b) {
            continue;
        }
        held.push(b);
        if let Some(next) = links.get(&b) {
            stack.extend(next.iter().copied());
        }
    }
    let group: HashSet<RigidBodyHandle> = held.iter().copied().collect();
    // The whole group counts as held only if nothing in it rests on the world.
    let supported = held.iter().any(|b| {
        grounded.contains(b)
            || links
                .get(b)
                .is_some_and(|n| n.iter().any(|o| !group.contains(o) && !tips.contains(o)))
    });
    if supported {
        return Vec::new();
    }
    rig.bolt_handles()
        .iter()
        .copied()
        .filter(|h| group.contains(h))
        .collect()
}

/// Points sampled along each shaft for [`between_tips`].
const SHAFT_SAMPLES: usize = 23;

/// The bolts whose shaft axis passes between the fingertips now (inside the tips' width along
/// hand x, between their inner faces along y, from 6 mm under to 8 mm over the tip bottoms), and
/// the height of the highest of those axes over the lower tip bottom.
pub fn between_tips(rig: &SimRig) -> BetweenTips {
    let w = rig.world();
    let hand = rig.hand();
    let g = hand.geom;
    let inv = hand.iso().inverse();
    let shape = BoltShape::new(&rig.object);
    let tip =
        |i: usize| inv * nalgebra::Point3::from(vec_from(w.bodies[hand.tips[i]].translation()));
    let (a, b) = (tip(0), tip(1));
    let bottom = a.z.min(b.z) - g.tip_half[2];
    let (lo, hi) = (a.y.min(b.y) + g.tip_half[1], a.y.max(b.y) - g.tip_half[1]);
    let mut out = BetweenTips::default();
    for &h in rig.bolt_handles() {
        let iso = from_rapier(w.bodies[h].position());
        let top = (0..SHAFT_SAMPLES)
            .map(|k| {
                let z = -shape.shaft_len * k as f64 / (SHAFT_SAMPLES - 1) as f64;
                inv * (iso * nalgebra::Point3::new(0.0, 0.0, z))
            })
            .filter_map(|p| {
                let up = p.z - bottom;
                let inside = p.x.abs() <= g.tip_half[0] && p.y > lo && p.y < hi;
                (inside && (-6.0..=8.0).contains(&up)).then_some(up)
            })
            .reduce(f64::max);
        if let Some(top) = top {
            out.bolts += 1;
            out.top_axis_mm = Some(out.top_axis_mm.map_or(top, |t: f64| t.max(top)));
        }
    }
    out
}

pub fn ground_truth(rig: &SimRig) -> GroundTruth {
    let held = held_bolts(rig);
    let w = rig.world();
    let mut gt = GroundTruth {
        held: held.len() as u32,
        ..GroundTruth::default()
    };
    for &h in rig.bolt_handles() {
        if held.contains(&h) {
            continue;
        }
        let p = vec_from(w.bodies[h].translation());
        if in_bin(&rig.bins[1], p, 30.0) {
            gt.in_output_bin += 1;
        } else if !in_bin(&rig.bins[0], p, 60.0) {
            gt.lost += 1;
        }
    }
    gt
}
