//! What taught points mean, pure: a bin from two opposite inner corners (and, when it is turned,
//! a third along its x wall), and the workspace box that holds every place a pick goes.

use crate::pipeline::move_stop_start;
use crate::pose::Pose;
use crate::profile::{BinSection, Profile, REACH_BOX_MM};

/// Margin around every required point when the workspace box is grown, mm (x, y, z).
pub const BOX_MARGIN_MM: [f64; 3] = [10.0, 10.0, 5.0];
/// Headroom above the highest point a pick reaches (the lift over the approach height), mm.
pub const BOX_HEADROOM_MM: f64 = 10.0;

/// Yaw folded into (-90, 90]: a rectangle turned by 180° is the same bin.
pub fn fold_yaw(deg: f64) -> f64 {
    let y = (deg + 90.0).rem_euclid(180.0) - 90.0;
    if y <= -90.0 { y + 180.0 } else { y }
}

/// The bin whose inner corners the closed fingertips touched with the hand turned like the bin:
/// `c1` and `c2` diagonally opposite, `c3` (for a turned bin) the corner next to `c1` along the
/// bin's x. The taught TCP sits half a tip inside each wall (`tip` = fingertip x, y size, mm), so
/// the inner size is the corners' span plus the tips. Floor and depth come from `floor_z` (else
/// the old bin's). Without `c3` the old yaw is kept. Pure.
pub fn bin_from_corners(
    old: &BinSection,
    tip: [f64; 2],
    c1: Pose,
    c2: Pose,
    c3: Option<Pose>,
    floor_z: Option<f64>,
) -> BinSection {
    let yaw = c3.map_or(old.yaw_deg, |c3| {
        fold_yaw((c3.y - c1.y).atan2(c3.x - c1.x).to_degrees())
    });
    let (s, c) = yaw.to_radians().sin_cos();
    let (dx, dy) = (c2.x - c1.x, c2.y - c1.y);
    let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
    let n = if c3.is_some() { 3.0 } else { 2.0 };
    let rim = (c1.z + c2.z + c3.map_or(0.0, |p| p.z)) / n;
    let floor = floor_z.unwrap_or(old.center_mm[2]);
    BinSection {
        center_mm: [(c1.x + c2.x) / 2.0, (c1.y + c2.y) / 2.0, floor],
        size_mm: [u.abs() + tip[0], v.abs() + 2.0 * tip[1], rim - floor],
        yaw_deg: yaw,
    }
}

/// A bin with only its floor taught: the old outline, the new floor, the rim where it was.
pub fn bin_with_floor(old: &BinSection, floor_z: f64) -> BinSection {
    let rim = old.center_mm[2] + old.size_mm[2];
    BinSection {
        center_mm: [old.center_mm[0], old.center_mm[1], floor_z],
        size_mm: [old.size_mm[0], old.size_mm[1], rim - floor_z],
        yaw_deg: old.yaw_deg,
    }
}

/// The four inner corners of `bin` at height `z`.
fn corners(bin: &BinSection, z: f64) -> [(String, Pose); 4] {
    let (s, c) = bin.yaw_deg.to_radians().sin_cos();
    let (hu, hv) = (bin.size_mm[0] / 2.0, bin.size_mm[1] / 2.0);
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(a, b): (f64, f64)| {
        let (u, v) = (a * hu, b * hv);
        let p = Pose::at(
            bin.center_mm[0] + u * c - v * s,
            bin.center_mm[1] + u * s + v * c,
            z,
        );
        (format!("corner ({a:+}, {b:+})"), p)
    })
}

/// Every place a pick, a capture or a technician's move sends the hand, by name: both bins'
/// corners at their floors and at the highest height a pick reaches, both ends of the
/// move-and-stop, and home.
pub fn required_points(profile: &Profile) -> Vec<(String, Pose)> {
    let rig = profile.rig();
    let top = rig.bin.center_mm[2]
        + profile.control().approach_height_mm.max(rig.bin.size_mm[2])
        + profile.grasp().lift_mm;
    let mut out = Vec::new();
    for (name, bin) in [("pick bin", &rig.bin), ("output bin", &rig.output_bin)] {
        for z in [bin.center_mm[2], top] {
            for (c, p) in corners(bin, z) {
                out.push((format!("{name} {c} at z {z:.1}"), p));
            }
        }
    }
    let m = profile.move_stop();
    let start = move_stop_start(profile, super::super::motion::approach_z(profile));
    out.push(("move-and-stop start".into(), start));
    out.push((
        "move-and-stop end".into(),
        Pose {
            z: top,
            ..start.translated_local(m.distance_mm, 0.0, 0.0)
        },
    ));
    out.push(("home".into(), super::super::motion::home_pose(profile)));
    out
}

/// The workspace box grown around [`required_points`] by [`BOX_MARGIN_MM`] (z by
/// [`BOX_HEADROOM_MM`] on top), mm.
pub fn grown_box(profile: &Profile) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (_, p) in required_points(profile) {
        for (i, v) in [p.x, p.y, p.z].into_iter().enumerate() {
            lo[i] = lo[i].min(v - BOX_MARGIN_MM[i]);
            hi[i] = hi[i].max(v + BOX_MARGIN_MM[i]);
        }
    }
    hi[2] += BOX_HEADROOM_MM - BOX_MARGIN_MM[2];
    let round = |v: f64| (v * 10.0).round() / 10.0;
    (lo.map(round), hi.map(round))
}

/// What does not fit: each required point outside the profile's workspace box, and each side of
/// that box beyond the arm's reach ([`REACH_BOX_MM`]). Empty when everything fits.
pub fn misfits(profile: &Profile) -> Vec<String> {
    let s = profile.safety();
    let mut out: Vec<String> = required_points(profile)
        .into_iter()
        .filter(|(_, p)| !p.within(&s.workspace_min_mm, &s.workspace_max_mm))
        .map(|(name, p)| {
            format!(
                "{name} ({:.1}, {:.1}, {:.1}) mm is outside the workspace box {:?}..{:?} mm",
                p.x, p.y, p.z, s.workspace_min_mm, s.workspace_max_mm
            )
        })
        .collect();
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        if s.workspace_min_mm[i] < REACH_BOX_MM.0[i] || s.workspace_max_mm[i] > REACH_BOX_MM.1[i] {
            out.push(format!(
                "the workspace's {axis} range {:.1}..{:.1} mm passes the arm's reach {:.1}..{:.1} mm",
                s.workspace_min_mm[i], s.workspace_max_mm[i], REACH_BOX_MM.0[i], REACH_BOX_MM.1[i]
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bin(yaw: f64) -> BinSection {
        BinSection {
            center_mm: [250.0, -60.0, 0.0],
            size_mm: [90.0, 70.0, 40.0],
            yaw_deg: yaw,
        }
    }

    /// Where the TCP sits when the closed tips touch the corner (a, b) of `b` at the rim.
    fn touch(b: &BinSection, tip: [f64; 2], a: f64, bb: f64) -> Pose {
        let (s, c) = b.yaw_deg.to_radians().sin_cos();
        let u = a * (b.size_mm[0] / 2.0 - tip[0] / 2.0);
        let v = bb * (b.size_mm[1] / 2.0 - tip[1]);
        Pose::at(
            b.center_mm[0] + u * c - v * s,
            b.center_mm[1] + u * s + v * c,
            b.center_mm[2] + b.size_mm[2],
        )
    }

    #[test]
    fn three_corners_give_back_a_turned_bin() {
        let tip = [10.0, 2.0];
        let truth = BinSection {
            center_mm: [262.0, -48.0, -5.0],
            ..bin(4.0)
        };
        let c1 = touch(&truth, tip, -1.0, -1.0);
        let c2 = touch(&truth, tip, 1.0, 1.0);
        let c3 = touch(&truth, tip, 1.0, -1.0);
        let b = bin_from_corners(&bin(0.0), tip, c1, c2, Some(c3), Some(-5.0));
        for i in 0..3 {
            assert!((b.center_mm[i] - truth.center_mm[i]).abs() < 1e-9, "{b:?}");
            assert!((b.size_mm[i] - truth.size_mm[i]).abs() < 1e-9, "{b:?}");
        }
        assert!((b.yaw_deg - 4.0).abs() < 1e-9);
        // Two corners keep the old yaw; a bin turned 180° is the same bin.
        let b2 = bin_from_corners(&bin(0.0), tip, c1, c2, None, None);
        assert_eq!(b2.yaw_deg, 0.0);
        assert_eq!(fold_yaw(184.0), 4.0);
        assert_eq!(fold_yaw(-90.0), 90.0);
    }

    #[test]
    fn the_grown_box_holds_every_required_point_and_a_small_one_says_what_is_out() {
        let p = Profile::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/profiles/m6-cobotta.toml"
        ))
        .unwrap();
        let (lo, hi) = grown_box(&p);
        let grown = p
            .edited(|r| {
                r.safety.workspace_min_mm = lo;
                r.safety.workspace_max_mm = hi;
            })
            .unwrap();
        assert_eq!(misfits(&grown), Vec::<String>::new());
        let small = p.edited(|r| r.safety.workspace_max_mm[0] = 290.0).unwrap();
        let m = misfits(&small);
        assert!(
            m.iter().any(|l| l.starts_with("move-and-stop end")),
            "{m:?}"
        );
        assert!(!m.iter().any(|l| l.starts_with("home")), "{m:?}");
    }

    #[test]
    fn a_floor_alone_keeps_the_rim() {
        let b = bin_with_floor(&bin(0.0), -5.0);
        assert_eq!((b.center_mm[2], b.size_mm[2]), (-5.0, 45.0));
    }
}
