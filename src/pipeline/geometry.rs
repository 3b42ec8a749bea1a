//! Where the hand goes: random start points inside the known bin (paper §III-B), the limits that
//! keep the feedback from walking the fingers out of the bin, and the fixed move-and-stop path.
//!
//! The hand pose is the TCP (fingertip bottoms when the sheets are at rest); heights are relative
//! to the bin floor. The hand's yaw follows the bin's, so the fingers close along the bin's y.

use crate::pose::Pose;
use crate::profile::{Axis, BinSection, Profile};
use crate::rng::Rng;

/// Yaw the feedback may build up about hand z, degrees.
pub const MAX_YAW_DEG: f64 = 30.0;

/// How far inside the pick bin's walls the fingertips are kept, mm.
const WALL_CLEARANCE_MM: f64 = 1.0;

/// Half-extents (bin u along its x, v along its y) the TCP may use so both fingertips stay
/// [`WALL_CLEARANCE_MM`] inside the walls.
fn margins(profile: &Profile, bin: &BinSection, open_width: f64) -> (f64, f64) {
    let tip = profile.finger().tip_size_mm;
    let hu = (bin.size_mm[0] / 2.0 - tip[0] / 2.0 - WALL_CLEARANCE_MM).max(0.0);
    let hv = (bin.size_mm[1] / 2.0 - open_width / 2.0 - tip[1] - WALL_CLEARANCE_MM).max(0.0);
    (hu, hv)
}

fn to_base(bin: &BinSection, u: f64, v: f64) -> (f64, f64) {
    let (s, c) = bin.yaw_deg.to_radians().sin_cos();
    (
        bin.center_mm[0] + u * c - v * s,
        bin.center_mm[1] + u * s + v * c,
    )
}

fn to_bin(bin: &BinSection, x: f64, y: f64) -> (f64, f64) {
    let (s, c) = bin.yaw_deg.to_radians().sin_cos();
    let (dx, dy) = (x - bin.center_mm[0], y - bin.center_mm[1]);
    (dx * c + dy * s, -dx * s + dy * c)
}

/// A uniformly random start point over the pick bin at the approach height.
pub fn random_start(profile: &Profile, rng: &mut Rng) -> Pose {
    let bin = &profile.rig().bin;
    let (hu, hv) = margins(profile, bin, profile.grasp().open_width_mm);
    let u = rng.range(-hu, hu.max(f64::MIN_POSITIVE));
    let v = rng.range(-hv, hv.max(f64::MIN_POSITIVE));
    let (x, y) = to_base(bin, u, v);
    Pose {
        x,
        y,
        z: bin.center_mm[2] + profile.control().approach_height_mm,
        rx: 0.0,
        ry: 0.0,
        rz: bin.yaw_deg,
    }
}

/// Keep a feedback set-point inside the pick bin, above its floor, within the tilt limits and
/// inside the safety workspace.
pub fn clamp_to_bin(profile: &Profile, p: Pose) -> Pose {
    let bin = &profile.rig().bin;
    let (hu, hv) = margins(profile, bin, profile.grasp().open_width_mm);
    let (u, v) = to_bin(bin, p.x, p.y);
    let (x, y) = to_base(bin, u.clamp(-hu, hu), v.clamp(-hv, hv));
    let yaw = bin.yaw_deg;
    let tilt = profile.control().max_tilt_deg;
    clamp_to_workspace(
        profile,
        Pose {
            x,
            y,
            z: p.z.max(bin.center_mm[2]),
            rx: p.rx.clamp(-tilt, tilt),
            ry: p.ry.clamp(-tilt, tilt),
            rz: p.rz.clamp(yaw - MAX_YAW_DEG, yaw + MAX_YAW_DEG),
        },
    )
}

pub fn clamp_to_workspace(profile: &Profile, p: Pose) -> Pose {
    let s = profile.safety();
    Pose {
        x: p.x.clamp(s.workspace_min_mm[0], s.workspace_max_mm[0]),
        y: p.y.clamp(s.workspace_min_mm[1], s.workspace_max_mm[1]),
        z: p.z.clamp(s.workspace_min_mm[2], s.workspace_max_mm[2]),
        ..p
    }
}

/// The move-and-stop runs over the pick bin, centred on it, at height `z`, upright, along the
/// profile's hand axis. A bolt it shakes loose falls back into the bin unless the path is longer
/// than the bin: the sim's 100 mm over 90 mm ends 5 mm beyond each wall (the tips 10 mm,
/// [`move_stop_overhang_mm`]), and a bolt let go at either end can fall on the table (records
/// count it as `dropped_outside`).
pub fn move_stop_start(profile: &Profile, z: f64) -> Pose {
    let bin = &profile.rig().bin;
    let half = profile.move_stop().distance_mm / 2.0;
    let (u, v) = match profile.move_stop().axis {
        Axis::X => (-half, 0.0),
        Axis::Y => (0.0, -half),
    };
    let (x, y) = to_base(bin, u, v);
    Pose {
        x,
        y,
        z,
        rx: 0.0,
        ry: 0.0,
        rz: bin.yaw_deg,
    }
}

/// How far the fingertips pass beyond the pick bin's walls at the ends of the move-and-stop, mm
/// (0 when the path fits): a bolt the move shakes loose there can fall outside the bin.
pub fn move_stop_overhang_mm(profile: &Profile) -> f64 {
    let bin = &profile.rig().bin;
    let half = profile.move_stop().distance_mm / 2.0;
    // The jaws are shut on what they hold: the tips' own extent along the move.
    let (hu, hv) = margins(profile, bin, 0.0);
    let reach = match profile.move_stop().axis {
        Axis::X => hu,
        Axis::Y => hv,
    };
    // `margins` keeps the tips that far inside the walls.
    (half - reach - WALL_CLEARANCE_MM).max(0.0)
}

/// Whether base-frame (x, y) lies over `bin`, at least `margin` inside its walls.
pub fn inside_bin(bin: &BinSection, x: f64, y: f64, margin: f64) -> bool {
    let (u, v) = to_bin(bin, x, y);
    u.abs() <= bin.size_mm[0] / 2.0 - margin && v.abs() <= bin.size_mm[1] / 2.0 - margin
}

/// Over the centre of a bin at height `z`, upright.
pub fn over_bin(bin: &BinSection, z: f64) -> Pose {
    Pose {
        x: bin.center_mm[0],
        y: bin.center_mm[1],
        z,
        rx: 0.0,
        ry: 0.0,
        rz: bin.yaw_deg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile() -> Profile {
        Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml")).unwrap()
    }

    #[test]
    fn start_points_stay_inside_the_bin() {
        let p = profile();
        let bin = p.rig().bin.clone();
        let mut rng = Rng::new(3);
        for _ in 0..500 {
            let s = random_start(&p, &mut rng);
            let (u, v) = to_bin(&bin, s.x, s.y);
            assert!(u.abs() <= bin.size_mm[0] / 2.0 - 5.0, "u {u}");
            assert!(v.abs() <= bin.size_mm[1] / 2.0 - 10.0, "v {v}");
            assert_eq!(s.z, bin.center_mm[2] + p.control().approach_height_mm);
        }
    }

    #[test]
    fn clamping_holds_the_hand_in_the_bin_with_yaw() {
        let p = profile()
            .edited(|r| r.rig.bin.yaw_deg = 30.0)
            .expect("valid");
        let far = Pose {
            x: 400.0,
            y: 100.0,
            z: -50.0,
            rx: 40.0,
            ry: 0.0,
            rz: -90.0,
        };
        let c = clamp_to_bin(&p, far);
        let (u, v) = to_bin(&p.rig().bin, c.x, c.y);
        let (hu, hv) = margins(&p, &p.rig().bin, p.grasp().open_width_mm);
        assert!((u - hu).abs() < 1e-9 && (v - hv).abs() < 1e-9, "{u} {v}");
        assert_eq!(c.z, 0.0);
        assert_eq!(c.rx, p.control().max_tilt_deg);
        assert_eq!(c.rz, 30.0 - MAX_YAW_DEG);
    }

    #[test]
    fn the_move_stop_overhang_is_how_far_the_tips_pass_the_walls() {
        // 100 mm centred over a 90 mm bin, tips 10 mm along x: 50 + 5 − 45 = 10 mm beyond.
        let p = profile();
        assert!((move_stop_overhang_mm(&p) - 10.0).abs() < 1e-9);
        let long = p.edited(|r| r.rig.bin.size_mm[0] = 120.0).expect("valid");
        assert_eq!(move_stop_overhang_mm(&long), 0.0);
        // Along y the tips are 2 mm thick either side of the grip: 50 + 2 − 35 = 17 mm.
        let along_y = p.edited(|r| r.move_stop.axis = Axis::Y).expect("valid");
        assert!((move_stop_overhang_mm(&along_y) - 17.0).abs() < 1e-9);
    }

    #[test]
    fn move_stop_is_centred_over_the_bin() {
        let p = profile();
        let s = move_stop_start(&p, 70.0);
        let end = s.translated_local(p.move_stop().distance_mm, 0.0, 0.0);
        let bin = &p.rig().bin;
        assert!(((s.x + end.x) / 2.0 - bin.center_mm[0]).abs() < 1e-9);
        assert!((end.y - bin.center_mm[1]).abs() < 1e-9);
    }
}
