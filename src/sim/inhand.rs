//! Where held bolts sit in the fingertips (for matching staged grasps to real picks): each held
//! bolt's pose in the hand frame and its contact points on the tips, in the tips' own frames.

use super::SimRig;
use super::truth::held_bolts;
use super::world::from_rapier;
use nalgebra::Isometry3;

/// One contact point of a held bolt on a fingertip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipContact {
    /// 0 = finger 1 (+y).
    pub finger: usize,
    /// Height above the tip's lower end, mm (0 = the lower edge, tip height = the sheet end).
    pub height_mm: f64,
    /// Along hand x from the tip's centre, mm.
    pub x_mm: f64,
}

/// A held bolt: its body pose in the hand frame (TCP origin) and where it touches the tips.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldBolt {
    pub pose: Isometry3<f64>,
    pub contacts: Vec<TipContact>,
}

impl HeldBolt {
    /// Angle of the bolt axis (body +z) from the hand's horizontal plane, degrees (±90 = vertical).
    pub fn elevation_deg(&self) -> f64 {
        let a = self.pose.rotation * nalgebra::Vector3::z();
        a.z.clamp(-1.0, 1.0).asin().to_degrees()
    }

    /// Yaw of the axis in the hand's xy plane from hand x, degrees in (−90, 90] (axis sign
    /// ignored): 0 = along the move-and-stop.
    pub fn yaw_deg(&self) -> f64 {
        let a = self.pose.rotation * nalgebra::Vector3::z();
        let mut y = a.y.atan2(a.x).to_degrees();
        if y > 90.0 {
            y -= 180.0;
        } else if y <= -90.0 {
            y += 180.0;
        }
        y
    }
}

/// The bolts held now (as the ground truth counts them) with their tip contacts.
pub fn held_in_hand(rig: &SimRig) -> Vec<HeldBolt> {
    let w = rig.world();
    let hand = rig.hand();
    let inv = hand.iso().inverse();
    let hz = hand.geom.tip_half[2];
    let held = held_bolts(rig);
    held.iter()
        .map(|&b| {
            let pose = inv * from_rapier(w.bodies[b].position());
            let mut contacts = Vec::new();
            for pair in w.narrow_phase.contact_pairs() {
                let (Some(c1), Some(c2)) = (
                    w.colliders.get(pair.collider1),
                    w.colliders.get(pair.collider2),
                ) else {
                    continue;
                };
                let (p1, p2) = (c1.parent(), c2.parent());
                for (finger, &tip) in hand.tips.iter().enumerate() {
                    // The tip's collider sits at its body origin (the tip centre).
                    let tip_first = match (p1, p2) {
                        (Some(a), Some(o)) if a == tip && o == b => true,
                        (Some(o), Some(a)) if a == tip && o == b => false,
                        _ => continue,
                    };
                    for m in pair.manifolds() {
                        for pt in &m.points {
                            if pt.dist > 0.05 {
                                continue;
                            }
                            let p = if tip_first { pt.local_p1 } else { pt.local_p2 };
                            contacts.push(TipContact {
                                finger,
                                height_mm: p.z as f64 + hz,
                                x_mm: p.x as f64,
                            });
                        }
                    }
                }
            }
            HeldBolt { pose, contacts }
        })
        .collect()
}
