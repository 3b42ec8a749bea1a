//! One bolt as a compound rigid body: a hexagonal-prism head (convex hull; a round head rolls
//! away before the grasp) and a capsule shaft, with the Table I mass split by volume.
//! Body frame: origin where the shaft meets the head, +z through the head.

use super::world::{G_BOLT, LENGTH_UNIT, v3};
use crate::profile::ObjectSection;
use rapier3d::prelude::*;

/// A bolt drifting slower than this (mm/s) …
pub const SLEEP_SPEED_MM_S: f64 = 2.0;
/// … for this long (s) falls asleep until something touches it.
pub const SLEEP_AFTER_S: f64 = 0.2;

/// Facets of the shaft prism.
pub const SHAFT_FACETS: usize = 12;

/// Geometry of one bolt in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoltShape {
    /// Across flats of the hex head.
    pub head_af: f64,
    pub head_h: f64,
    pub shaft_r: f64,
    pub shaft_len: f64,
    pub mass_kg: f64,
    pub friction: f64,
}

impl BoltShape {
    pub fn new(o: &ObjectSection) -> BoltShape {
        BoltShape {
            head_af: o.head_diameter_mm,
            head_h: o.head_height_mm,
            shaft_r: o.screw_diameter_mm / 2.0,
            shaft_len: o.length_mm,
            mass_kg: o.mass_g * 1e-3,
            friction: o.friction,
        }
    }

    /// Circumradius of the hexagon.
    pub fn head_circumradius(&self) -> f64 {
        self.head_af / 3f64.sqrt()
    }

    /// Bounding radius about the body origin (for spacing the drop).
    pub fn reach(&self) -> f64 {
        self.shaft_len.max(self.head_h + self.head_circumradius())
    }

    fn volumes(&self) -> (f64, f64) {
        let s = self.head_circumradius();
        let head = 1.5 * 3f64.sqrt() * s * s * self.head_h;
        let shaft = std::f64::consts::PI * self.shaft_r * self.shaft_r * self.shaft_len;
        (head, shaft)
    }

    /// Insert a dynamic bolt at `pose`; returns its body handle.
    pub fn insert(
        &self,
        w: &mut PhysicsWorld,
        pose: rapier3d::math::Pose,
        angular_damping: f64,
    ) -> RigidBodyHandle {
        let body = w.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .angular_damping(angular_damping as Real),
        );
        // Sleep thresholds for mm-scale rest: the stiff contacts leave a µm jitter that keeps the
        // default (0.5 mm/s drift) awake forever, and every awake bolt costs solver time.
        if let Some(b) = w.bodies.get_mut(body) {
            let a = b.activation_mut();
            a.normalized_linear_threshold = (SLEEP_SPEED_MM_S / LENGTH_UNIT) as Real;
            a.time_until_sleep = SLEEP_AFTER_S as Real;
        }
        let groups = InteractionGroups::new(G_BOLT, Group::ALL, InteractionTestMode::And);
        let (vh, vs) = self.volumes();
        let m_head = self.mass_kg * vh / (vh + vs);
        let m_shaft = self.mass_kg - m_head;
        let s = self.head_circumradius();
        let mut pts = Vec::with_capacity(12);
        for k in 0..6 {
            let a = std::f64::consts::FRAC_PI_3 * k as f64;
            for z in [0.0, self.head_h] {
                pts.push(v3(s * a.cos(), s * a.sin(), z));
            }
        }
        if let Some(head) = ColliderBuilder::convex_hull(&pts) {
            w.insert_collider(
                head.mass(m_head as Real)
                    .friction(self.friction as Real)
                    .collision_groups(groups)
                    .build(),
                Some(body),
            );
        }
        // The threaded shaft as a 12-sided prism, not a round capsule: the facets stand in for the
        // thread crests and give the rolling resistance rapier lacks, so two bolts squeezed side
        // by side cannot counter-roll out of the grasp.
        let r = self.shaft_r;
        let mut pts = Vec::with_capacity(2 * SHAFT_FACETS);
        for k in 0..SHAFT_FACETS {
            let a = std::f64::consts::TAU * (k as f64 + 0.5) / SHAFT_FACETS as f64;
            for z in [0.0, -self.shaft_len] {
                pts.push(v3(r * a.cos(), r * a.sin(), z));
            }
        }
        let Some(shaft) = ColliderBuilder::convex_hull(&pts) else {
            return body;
        };
        let shaft = shaft
            .mass(m_shaft as Real)
            .friction(self.friction as Real)
            .collision_groups(groups)
            .build();
        w.insert_collider(shaft, Some(body));
        body
    }
}
