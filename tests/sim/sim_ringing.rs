//! The vibration the count estimator listens to comes from the fingertip (plus held bolts)
//! ringing on the compliant sheet after the move-and-stop. Staged grasps, small piles.

use crate::common::*;
use ffpick::profile::Profile;
use ffpick::profile::SheetShape;
use ffpick::rig::GraspPose;

const DT: f64 = 0.005;

fn ringing(name: &str, sheet: SheetShape, count: u32, pose: GraspPose) -> Vec<f64> {
    staged_ringing(&small(name, 4), sheet, count, pose)
}

/// [`ringing`] of profile `name` with the M6 profile's fingertip plate, gripped at 0.5 N.
fn ringing_on_m6_finger(name: &str, count: u32, pose: GraspPose) -> Vec<f64> {
    let m6 = small("m6-sim", 4).finger().clone();
    let p = small(name, 4)
        .edited(|r| {
            r.grasp.close_force_n = 0.5;
            r.finger.tip_size_mm = m6.tip_size_mm;
            r.finger.tip_mass_g = m6.tip_mass_g;
        })
        .expect("profile");
    staged_ringing(&p, SheetShape::Bar, count, pose)
}

fn staged_ringing(p: &Profile, sheet: SheetShape, count: u32, pose: GraspPose) -> Vec<f64> {
    let p = p.edited(|r| r.finger.sheet = sheet).expect("profile");
    let (trace, truth) = staged_movestop(&p, count, pose, 1);
    let name = &p.object().name;
    assert_eq!(truth.held, count, "{name}: {count} in {pose:?} not held");
    after_stop(&p, &trace)
}

#[test]
fn empty_fingers_ring_as_a_damped_oscillation_in_the_2_to_20_hz_band() {
    let x = ringing("m6-sim", SheetShape::Bar, 0, GraspPose::HeadHorizontal);
    // Scan well beyond the band so the check can fail both ways.
    let f = dominant_hz(&x, DT, 0.5, 60.0);
    assert!((2.0..=20.0).contains(&f), "empty t2 rings at {f:.2} Hz");
    let peak = |s: &[f64]| s.iter().fold(0f64, |a, v| a.max(v.abs()));
    let early = peak(&x[..40]);
    let late = peak(&x[x.len() - 40..]);
    assert!(early >= 0.3, "no ringing after the stop: peak {early}°");
    assert!(late < 0.5 * early, "does not decay: {early}° then {late}°");
}

#[test]
fn the_bar_sheet_rings_more_than_the_cross_sheet() {
    for (count, pose) in [
        (0, GraspPose::HeadHorizontal),
        (1, GraspPose::ShaftHorizontal),
    ] {
        let bar = ringing("m6-sim", SheetShape::Bar, count, pose);
        let cross = ringing("m6-sim", SheetShape::Cross, count, pose);
        let (eb, ec) = (
            band_energy(&bar, DT, 2.0, 20.0),
            band_energy(&cross, DT, 2.0, 20.0),
        );
        assert!(eb > ec, "{count} bolts: bar {eb:.1} <= cross {ec:.1}");
    }
}

/// Ringing frequencies with 0, 1 and 2 bolts, all at a 0.5 N grip between the M6 profile's plates:
/// the grip couples the bolts to the tips and the plate's J sets the empty ringing, so comparing
/// objects by mass needs the same grip and finger (the M3 profile grips at 0.4 N with 20 mm wide
/// plates).
fn frequencies(name: &str, pose: GraspPose) -> [f64; 3] {
    [0, 1, 2].map(|n| {
        let x = ringing_on_m6_finger(name, n, pose);
        dominant_hz(&x, DT, 0.5, 60.0)
    })
}

#[test]
fn more_held_mass_rings_lower_and_m3_differences_are_smaller() {
    for pose in [GraspPose::HeadHorizontal, GraspPose::ShaftHorizontal] {
        let m6 = frequencies("m6-sim", pose);
        let m3 = frequencies("m3-sim", pose);
        for (name, f) in [("M6", m6), ("M3", m3)] {
            assert!(
                f[0] > f[1] && f[1] > f[2],
                "{name} {pose:?}: 0/1/2 bolts ring at {f:?} Hz"
            );
        }
        // Lighter bolts shift the frequency less: overall, for the first bolt, and (relative)
        // for the second.
        assert!(
            m3[0] - m3[2] < m6[0] - m6[2],
            "{pose:?}: M3 {m3:?} vs M6 {m6:?}"
        );
        assert!(
            m3[0] - m3[1] < m6[0] - m6[1],
            "{pose:?}: M3 {m3:?} vs M6 {m6:?}"
        );
        assert!(
            m3[1] / m3[2] < m6[1] / m6[2],
            "{pose:?}: M3 {m3:?} vs M6 {m6:?}"
        );
    }
}

/// The empty finger is a physical pendulum on a torsion spring: f = √(k/J)/2π, J of the tip
/// plate about the sheet. The simulated ringing follows the hand calculation when k changes.
#[test]
fn empty_ringing_follows_the_torsion_spring_formula() {
    for scale in [1.0, 0.5] {
        let p = small("m6-sim", 4)
            .edited(|r| r.finger.bar.t2_stiffness_nm_per_rad *= scale)
            .expect("profile");
        let f = p.finger();
        let m = f.tip_mass_g * 1e-3;
        let [w, _, h] = f.tip_size_mm.map(|v| v * 1e-3);
        let j = m * (w * w + h * h) / 12.0 + m * (f.tip_hang_mm * 1e-3).powi(2);
        let s = p.sheet();
        let k = s.t2_stiffness_nm_per_rad;
        let zeta = s.t2_damping_nms_per_rad / (2.0 * (k * j).sqrt());
        let expected = (k / j).sqrt() / std::f64::consts::TAU * (1.0 - zeta * zeta).sqrt();
        let (trace, _) = staged_movestop(&p, 0, GraspPose::HeadHorizontal, 1);
        let got = dominant_hz(&after_stop(&p, &trace), DT, 0.5, 60.0);
        assert!(
            (got - expected).abs() < 0.1 * expected,
            "k×{scale}: rings at {got:.2} Hz, the formula says {expected:.2} Hz"
        );
    }
}
