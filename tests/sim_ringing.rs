//! The vibration the count estimator listens to comes from the fingertip (plus held bolts)
//! ringing on the compliant sheet after the move-and-stop. Staged grasps, small piles.

mod common;
use common::*;
use ffpick::profile::SheetShape;
use ffpick::rig::GraspPose;

const DT: f64 = 0.005;

fn ringing(name: &str, sheet: SheetShape, count: u32, pose: GraspPose) -> Vec<f64> {
    let p = small(name, 4)
        .edited(|r| r.finger.sheet = sheet)
        .expect("profile");
    let (trace, truth) = staged_movestop(&p, count, pose, 1);
    assert_eq!(truth.held, count, "{name} {count} in {pose:?} not held");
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

fn frequencies(name: &str, pose: GraspPose) -> [f64; 3] {
    [0, 1, 2].map(|n| {
        let x = ringing(name, SheetShape::Bar, n, pose);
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
