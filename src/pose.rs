//! Hand pose in the robot base frame: position in mm, orientation as rx, ry, rz in degrees
//! (R = Rz·Ry·Rx, the COBOTTA's convention). The hand frame has z up and the fingers pointing down,
//! so the identity orientation is "gripper vertical above the bin".

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub rx: f64,
    pub ry: f64,
    pub rz: f64,
}

impl Pose {
    pub fn at(x: f64, y: f64, z: f64) -> Pose {
        Pose {
            x,
            y,
            z,
            ..Pose::default()
        }
    }

    /// The first six numbers of `v` as x, y, z (mm), rx, ry, rz (°) — the order of every pose
    /// vector on the wire. `None` if there are fewer than six or one of them is not finite.
    pub fn from_slice(v: &[f64]) -> Option<Pose> {
        match v {
            [x, y, z, rx, ry, rz, ..] if v[..6].iter().all(|a| a.is_finite()) => Some(Pose {
                x: *x,
                y: *y,
                z: *z,
                rx: *rx,
                ry: *ry,
                rz: *rz,
            }),
            _ => None,
        }
    }

    pub fn position(&self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.z)
    }

    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(
            self.rx.to_radians(),
            self.ry.to_radians(),
            self.rz.to_radians(),
        )
    }

    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.position()), self.rotation())
    }

    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        let (rx, ry, rz) = iso.rotation.euler_angles();
        let t = iso.translation.vector;
        Pose {
            x: t.x,
            y: t.y,
            z: t.z,
            rx: rx.to_degrees(),
            ry: ry.to_degrees(),
            rz: rz.to_degrees(),
        }
    }

    /// Move by `(dx, dy, dz)` mm expressed in the hand frame.
    pub fn translated_local(&self, dx: f64, dy: f64, dz: f64) -> Pose {
        let d = self.rotation() * Vector3::new(dx, dy, dz);
        Pose {
            x: self.x + d.x,
            y: self.y + d.y,
            z: self.z + d.z,
            ..*self
        }
    }

    /// Rotate about the hand's own x and z axes by the given degrees (x first).
    pub fn rotated_local(&self, rx_deg: f64, rz_deg: f64) -> Pose {
        let q = self.rotation()
            * UnitQuaternion::from_euler_angles(rx_deg.to_radians(), 0.0, 0.0)
            * UnitQuaternion::from_euler_angles(0.0, 0.0, rz_deg.to_radians());
        let iso = Isometry3::from_parts(Translation3::from(self.position()), q);
        Pose::from_isometry(&iso)
    }

    /// Linear interpolation of position and Euler angles; fine for the small rotations of a pick.
    pub fn lerp(&self, to: &Pose, s: f64) -> Pose {
        let l = |a: f64, b: f64| a + (b - a) * s;
        Pose {
            x: l(self.x, to.x),
            y: l(self.y, to.y),
            z: l(self.z, to.z),
            rx: l(self.rx, to.rx),
            ry: l(self.ry, to.ry),
            rz: l(self.rz, to.rz),
        }
    }

    /// Is the position finite and inside the box `lo..=hi` (mm, base frame)? The angles are not
    /// looked at.
    pub fn within(&self, lo: &[f64; 3], hi: &[f64; 3]) -> bool {
        let v = [self.x, self.y, self.z];
        (0..3).all(|i| v[i].is_finite() && v[i] >= lo[i] && v[i] <= hi[i])
    }

    pub fn distance_mm(&self, other: &Pose) -> f64 {
        (self.position() - other.position()).norm()
    }

    /// Largest Euler-angle difference, degrees.
    pub fn angle_diff_deg(&self, other: &Pose) -> f64 {
        [self.rx - other.rx, self.ry - other.ry, self.rz - other.rz]
            .iter()
            .map(|d| d.abs())
            .fold(0.0, f64::max)
    }

    /// Size of the move to `other` in the one step metric of motion, safety and the virtual
    /// COBOTTA: `max(|Δposition| mm, MM_PER_DEG · max|Δangle| °)`, so a pure rotation is paced
    /// like a translation.
    pub fn step_mm(&self, other: &Pose) -> f64 {
        self.distance_mm(other)
            .max(self.angle_diff_deg(other) * MM_PER_DEG)
    }
}

/// How far one degree of rotation counts in [`Pose::step_mm`], mm.
pub const MM_PER_DEG: f64 = 0.5;

impl std::fmt::Display for Pose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "({:.1}, {:.1}, {:.1}) mm  ({:.1}, {:.1}, {:.1})°",
            self.x, self.y, self.z, self.rx, self.ry, self.rz
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_moves_follow_the_hand_orientation() {
        let p = Pose {
            rz: 90.0,
            ..Pose::at(10.0, 0.0, 5.0)
        };
        let q = p.translated_local(1.0, 0.0, 0.0);
        assert!((q.x - 10.0).abs() < 1e-9 && (q.y - 1.0).abs() < 1e-9 && (q.z - 5.0).abs() < 1e-9);
        let r = Pose::at(0.0, 0.0, 0.0)
            .rotated_local(2.0, 0.0)
            .rotated_local(0.0, 3.0);
        // Rx(2)·Rz(3) is not Rz(3)·Rx(2): the Euler angles pick up a small ry.
        assert!(
            (r.rx - 2.0).abs() < 0.01 && (r.rz - 3.0).abs() < 0.01 && r.ry.abs() > 1e-4,
            "{r:?}"
        );
        let z = Pose::default().rotated_local(0.0, 3.0);
        assert!((z.rz - 3.0).abs() < 1e-9 && z.rx.abs() < 1e-9);
    }

    #[test]
    fn the_step_metric_counts_a_degree_as_half_a_millimetre() {
        let a = Pose::at(0.0, 0.0, 0.0);
        assert_eq!(a.step_mm(&Pose::at(3.0, 4.0, 0.0)), 5.0);
        let turned = Pose { rz: -8.0, ..a };
        assert_eq!(a.step_mm(&turned), 4.0);
        assert_eq!(turned.step_mm(&Pose { x: 5.0, ..turned }), 5.0);
    }

    #[test]
    fn poses_from_slices_need_six_finite_numbers() {
        let p = Pose::from_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, f64::NAN]).unwrap();
        assert_eq!(
            p,
            Pose {
                x: 1.0,
                y: 2.0,
                z: 3.0,
                rx: 4.0,
                ry: 5.0,
                rz: 6.0
            }
        );
        assert_eq!(Pose::from_slice(&[1.0, 2.0, 3.0, 4.0, 5.0]), None);
        assert_eq!(
            Pose::from_slice(&[1.0, 2.0, 3.0, 4.0, f64::INFINITY, 6.0]),
            None
        );
    }

    #[test]
    fn a_box_holds_its_edges_and_nothing_non_finite() {
        let (lo, hi) = ([0.0, -1.0, 0.0], [10.0, 1.0, 5.0]);
        assert!(Pose::at(10.0, -1.0, 0.0).within(&lo, &hi));
        assert!(!Pose::at(10.1, 0.0, 1.0).within(&lo, &hi));
        assert!(!Pose::at(f64::NAN, 0.0, 1.0).within(&lo, &hi));
        let turned = Pose {
            rz: f64::INFINITY,
            ..Pose::at(1.0, 0.0, 1.0)
        };
        assert!(turned.within(&lo, &hi), "angles are not the box's business");
    }

    #[test]
    fn isometry_round_trip() {
        let p = Pose {
            x: 1.0,
            y: 2.0,
            z: 3.0,
            rx: 10.0,
            ry: -20.0,
            rz: 30.0,
        };
        let q = Pose::from_isometry(&p.to_isometry());
        assert!(p.distance_mm(&q) < 1e-9 && p.angle_diff_deg(&q) < 1e-9);
    }
}
