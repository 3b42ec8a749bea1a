//! Rules that tie one section to another: sensor ranges bound the control set-points, the
//! sensor rate bounds the estimator band and the watchdog, the safety limits bound every speed,
//! acceleration and place the arm may go (the bins and the approach above them).

use super::checker::{Checker, fmt_f};
use crate::profile::raw::{BinSection, RawProfile, SafetySection};

pub(super) fn check_cross(c: &mut Checker<'_>, p: &RawProfile) {
    let (s, k, sf) = (&p.sensor, &p.control, &p.safety);
    if let Some(o) = p
        .rig
        .sim
        .as_ref()
        .and_then(|sim| sim.sensor_offsets.as_ref())
    {
        c.offsets(
            "rig.sim.sensor_offsets",
            o,
            s.tilt_range_deg,
            s.depression_max_mm,
        );
    }
    c.within(
        "control.d_ref_mm",
        k.d_ref_mm,
        0.0,
        2.0 * s.depression_max_mm,
    );
    c.within(
        "control.load_margin_mm",
        k.load_margin_mm,
        0.0,
        s.depression_max_mm - s.depression_rest_mm,
    );
    let e = &p.estimator;
    let nyquist = 500.0 / s.period_ms;
    if c.finite("estimator.band_hz[1]", e.band_hz[1])
        && (e.band_hz[1] <= e.band_hz[0] || e.band_hz[1] > nyquist)
    {
        c.fail(
            "estimator.band_hz[1]",
            fmt_f(e.band_hz[1]),
            format!("must be above band_hz[0] and at most the Nyquist rate {nyquist} Hz"),
        );
    }
    c.within(
        "safety.watchdog_ms",
        sf.watchdog_ms,
        2.0 * s.period_ms,
        super::WATCHDOG_MAX_MS,
    );
    check_limits(c, p);
    check_places(c, p);
}

/// Speeds and accelerations within the safety limits.
fn check_limits(c: &mut Checker<'_>, p: &RawProfile) {
    let (m, g, sf) = (&p.move_stop, &p.grasp, &p.safety);
    let over = |c: &mut Checker<'_>, key: &str, v: f64, limit: f64, limit_key: &str| {
        if v > limit {
            c.fail(key, fmt_f(v), format!("must not exceed {limit_key}"));
        }
    };
    let speed = sf.max_speed_mm_s;
    over(
        c,
        "move_stop.speed_mm_s",
        m.speed_mm_s,
        speed,
        "safety.max_speed_mm_s",
    );
    over(
        c,
        "grasp.travel_speed_mm_s",
        g.travel_speed_mm_s,
        speed,
        "safety.max_speed_mm_s",
    );
    let accel = sf.max_accel_mm_s2;
    if let Some(a) = g.empty_accel_mm_s2 {
        over(
            c,
            "grasp.empty_accel_mm_s2",
            a,
            accel,
            "safety.max_accel_mm_s2",
        );
    }
    over(
        c,
        "move_stop.accel_mm_s2",
        m.accel_mm_s2,
        accel,
        "safety.max_accel_mm_s2",
    );
}

/// Both bins' centres inside the safety box, and the approach point above the pick bin under its
/// ceiling: otherwise every task would be refused by the guard mid-run instead of the profile at
/// `check`. (Only the centre: a box narrower than the bin is how the guard's refusals are tested,
/// and the feedback keeps the hand where the box allows.)
fn check_places(c: &mut Checker<'_>, p: &RawProfile) {
    let sf = &p.safety;
    for (key, bin) in [
        ("rig.bin", &p.rig.bin),
        ("rig.output_bin", &p.rig.output_bin),
    ] {
        if !inside(bin, sf) {
            c.fail(
                &format!("{key}.center_mm"),
                format!("{:?}", bin.center_mm),
                "must lie inside the safety box (safety.workspace_min_mm..workspace_max_mm)",
            );
        }
    }
    let approach_z = p.rig.bin.center_mm[2] + p.control.approach_height_mm;
    if approach_z > sf.workspace_max_mm[2] {
        c.fail(
            "control.approach_height_mm",
            fmt_f(p.control.approach_height_mm),
            format!(
                "puts the approach at z = {approach_z} mm, above safety.workspace_max_mm[2] = {}",
                sf.workspace_max_mm[2]
            ),
        );
    }
}

/// The bin's centre within the box.
fn inside(bin: &BinSection, sf: &SafetySection) -> bool {
    (0..3).all(|i| (sf.workspace_min_mm[i]..=sf.workspace_max_mm[i]).contains(&bin.center_mm[i]))
}
