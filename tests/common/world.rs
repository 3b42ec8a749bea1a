//! The hidden cell: a world profile W that differs from the client's profile as a real cell
//! differs from its typed-in numbers, a virtual COBOTTA serving W, and scratch folders.

use std::path::PathBuf;

/// An empty scratch folder for test `name` under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("world-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

use ffpick::pose::Pose;
use ffpick::profile::{BinSection, Profile};

/// How the hidden cell differs from the client's profile: the pick bin 15 mm away along its
/// narrow side (y) and turned 4°, the output bin 10 mm away, both floors 5 mm lower.
pub const PICK_SHIFT_MM: [f64; 2] = [0.0, 15.0];
pub const PICK_TURN_DEG: f64 = 4.0;
pub const OUTPUT_SHIFT_MM: [f64; 2] = [10.0, 0.0];
pub const FLOOR_DROP_MM: f64 = 5.0;

/// The world profile W behind the virtual COBOTTA: `client`'s cell moved as the constants say,
/// with `bolts` in its pile.
pub fn hidden_world(client: &Profile, bolts: u32) -> Profile {
    client
        .edited(|r| {
            let b = &mut r.rig.bin;
            b.center_mm[0] += PICK_SHIFT_MM[0];
            b.center_mm[1] += PICK_SHIFT_MM[1];
            b.center_mm[2] -= FLOOR_DROP_MM;
            b.yaw_deg += PICK_TURN_DEG;
            let o = &mut r.rig.output_bin;
            o.center_mm[0] += OUTPUT_SHIFT_MM[0];
            o.center_mm[1] += OUTPUT_SHIFT_MM[1];
            o.center_mm[2] -= FLOOR_DROP_MM;
            r.rig.sim.as_mut().unwrap().bolts = bolts;
        })
        .unwrap()
}

/// Where the TCP is when the closed fingertips touch the inner corner (`a`, `b` = ±1 along the
/// bin's x, y) of `bin` at its rim, the hand turned like the bin (`tip`: fingertip x, y, mm) —
/// what a technician jogs to.
pub fn corner_touch(bin: &BinSection, tip: [f64; 3], a: f64, b: f64) -> Pose {
    let (s, c) = bin.yaw_deg.to_radians().sin_cos();
    let u = a * (bin.size_mm[0] / 2.0 - tip[0] / 2.0);
    let v = b * (bin.size_mm[1] / 2.0 - tip[1]);
    Pose {
        x: bin.center_mm[0] + u * c - v * s,
        y: bin.center_mm[1] + u * s + v * c,
        z: bin.center_mm[2] + bin.size_mm[2],
        rx: 0.0,
        ry: 0.0,
        rz: bin.yaw_deg,
    }
}

/// Largest difference of two bins: centre and size (mm) and yaw (°).
pub fn bin_error(a: &BinSection, b: &BinSection) -> (f64, f64) {
    let mm = (0..3)
        .map(|i| {
            (a.center_mm[i] - b.center_mm[i])
                .abs()
                .max((a.size_mm[i] - b.size_mm[i]).abs())
        })
        .fold(0.0, f64::max);
    (mm, (a.yaw_deg - b.yaw_deg).abs())
}
