//! The paper's 5-DoF feedback (Eqs. 1–5): hand corrections from the finger deformations,
//! limited per cycle. Pure: one sample in, one correction out.

use crate::pose::Pose;
use crate::profile::ControlSection;
use crate::sensor::Sample;

/// A per-cycle correction in the hand frame: translations in mm, rotations in degrees.
/// `rx` is right-handed about hand x (lifts finger 1, on +y, when positive); `rz` turns finger 1
/// toward +x when positive (i.e. about hand −z) so that Eq. 5 with a positive gain follows t2.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Correction {
    pub dx: f64,
    pub dy: f64,
    pub dz: f64,
    pub rx: f64,
    pub rz: f64,
}

impl Correction {
    /// The hand pose after applying this correction.
    pub fn apply(&self, pose: &Pose) -> Pose {
        pose.translated_local(self.dx, self.dy, self.dz)
            .rotated_local(self.rx, -self.rz)
    }
}

/// Eqs. 1–5 without limits (Eq. 2 with the profile's d1 − d2 insertion term, `kyd`).
pub fn raw_correction(s: &Sample, k: &ControlSection) -> Correction {
    let [f1, f2] = s.fingers;
    Correction {
        dx: k.kx * (f1.t2 + f2.t2),
        dy: k.ky * (f1.t1 + f2.t1) + k.kyd * (f1.d - f2.d),
        dz: k.kz * (f1.d + f2.d - k.d_ref_mm),
        rx: k.krx * (f1.d - f2.d),
        rz: k.krz * (f1.t2 - f2.t2),
    }
}

/// Eqs. 1–5 with the profile's per-cycle limits: translations within ±max_step_mm, the descent
/// also within approach_speed · period, rotations within ±max_step_deg.
pub fn feedback(s: &Sample, k: &ControlSection, period_s: f64) -> Correction {
    let c = raw_correction(s, k);
    let step = k.max_step_mm;
    let down = step.min(k.approach_speed_mm_s * period_s);
    Correction {
        dx: c.dx.clamp(-step, step),
        dy: c.dy.clamp(-step, step),
        dz: c.dz.clamp(-down, step),
        rx: c.rx.clamp(-k.max_step_deg, k.max_step_deg),
        rz: c.rz.clamp(-k.max_step_deg, k.max_step_deg),
    }
}

/// What Eqs. 1–5 still ask for in one sample, as absolute residuals, and whether each sheet is
/// loaded past rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seating {
    /// |t21 + t22| (Eq. 1), degrees.
    pub dx_deg: f64,
    /// |t11 + t12| (Eq. 2), degrees.
    pub dy_deg: f64,
    /// |d1 + d2 − d_ref| (Eq. 3), mm.
    pub dz_mm: f64,
    /// |d1 − d2| (Eq. 4), mm.
    pub rx_mm: f64,
    /// |t21 − t22| (Eq. 5), degrees.
    pub rz_deg: f64,
    /// Each sheet's d above `rest + load_margin`.
    pub loaded: [bool; 2],
}

impl Seating {
    pub fn of(s: &Sample, k: &ControlSection, rest_mm: f64) -> Seating {
        let [f1, f2] = s.fingers;
        let loaded = |d: f64| d > rest_mm + k.load_margin_mm + 1e-9;
        Seating {
            dx_deg: (f1.t2 + f2.t2).abs(),
            dy_deg: (f1.t1 + f2.t1).abs(),
            dz_mm: (f1.d + f2.d - k.d_ref_mm).abs(),
            rx_mm: (f1.d - f2.d).abs(),
            rz_deg: (f1.t2 - f2.t2).abs(),
            loaded: [loaded(f1.d), loaded(f2.d)],
        }
    }

    /// Every feedback inside its tolerance and both sheets loaded: the tips sit in the pile.
    pub fn seated(&self, k: &ControlSection) -> bool {
        self.dx_deg <= k.converge_tol_dx_deg
            && self.dy_deg <= k.converge_tol_dy_deg
            && self.dz_mm <= k.converge_tol_mm
            && self.rx_mm <= k.converge_tol_rx_mm
            && self.rz_deg <= k.converge_tol_rz_deg
            && self.loaded == [true, true]
    }

    /// Exactly one sheet loaded.
    pub fn one_finger(&self) -> bool {
        self.loaded[0] != self.loaded[1]
    }
}

/// Tracks the "fingers sit in the pile" condition (paper §III-C): [`Seating::seated`] for a run of
/// consecutive cycles.
#[derive(Debug, Clone, Default)]
pub struct Convergence {
    run: u32,
}

impl Convergence {
    pub fn update(&mut self, s: &Sample, k: &ControlSection, rest_mm: f64) -> bool {
        if Seating::of(s, k, rest_mm).seated(k) {
            self.run += 1;
        } else {
            self.run = 0;
        }
        self.run >= k.converge_cycles
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::FingerReading;

    fn gains() -> ControlSection {
        ControlSection {
            kx: 0.02,
            ky: 0.03,
            kyd: 0.0,
            kz: 0.2,
            krx: 0.5,
            krz: 0.05,
            d_ref_mm: 1.0,
            max_step_mm: 0.25,
            max_step_deg: 0.25,
            approach_speed_mm_s: 20.0,
            converge_tol_mm: 0.05,
            converge_tol_dx_deg: 1.0,
            converge_tol_dy_deg: 1.0,
            converge_tol_rx_mm: 0.1,
            converge_tol_rz_deg: 1.0,
            load_margin_mm: 0.05,
            converge_cycles: 3,
            max_tilt_deg: 12.0,
            feedback_timeout_s: 5.0,
            approach_height_mm: 40.0,
            retry_clearance_mm: None,
        }
    }

    fn sample(f1: (f64, f64, f64), f2: (f64, f64, f64)) -> Sample {
        let r = |(t1, t2, d)| FingerReading { t1, t2, d };
        Sample {
            fingers: [r(f1), r(f2)],
            ..Sample::default()
        }
    }

    #[test]
    fn equations_1_to_5_by_hand() {
        // t11=1.0 t21=2.0 d1=0.7 ; t12=-0.4 t22=0.5 d2=0.5
        let s = sample((1.0, 2.0, 0.7), (-0.4, 0.5, 0.5));
        let c = raw_correction(&s, &gains());
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(c.dx, 0.02 * 2.5), "dx {}", c.dx); // Eq. 1: 0.05
        assert!(close(c.dy, 0.03 * 0.6), "dy {}", c.dy); // Eq. 2: 0.018
        let k = ControlSection {
            kyd: 0.1,
            ..gains()
        };
        let c2 = raw_correction(&s, &k);
        // Plus the insertion term 0.1 · (0.7 − 0.5), toward finger 1 (the loaded one, on +y).
        assert!(close(c2.dy, 0.018 + 0.02), "dy {}", c2.dy);
        assert!(close(c.dz, 0.2 * (1.2 - 1.0)), "dz {}", c.dz); // Eq. 3: 0.04
        assert!(close(c.rx, 0.5 * 0.2), "rx {}", c.rx); // Eq. 4: 0.1
        assert!(close(c.rz, 0.05 * 1.5), "rz {}", c.rz); // Eq. 5: 0.075
    }

    #[test]
    fn limits_cap_each_axis() {
        let s = sample((4.0, 4.0, 0.15), (4.0, 4.0, 0.15));
        let c = feedback(&s, &gains(), 0.005);
        assert_eq!(c.dx, 0.16); // 0.02 * 8 is under the 0.25 cap
        assert_eq!(c.dy, 0.24);
        // Eq. 3 asks 0.2 * (0.3 - 1.0) = -0.14, the descent cap is 20 mm/s * 5 ms = 0.1.
        assert!((c.dz + 0.1).abs() < 1e-12, "dz {}", c.dz);
        assert_eq!(c.rx, 0.0);
        let hard = sample((4.0, 4.0, 2.0), (-4.0, -4.0, 0.15));
        let c = feedback(&hard, &gains(), 0.005);
        assert_eq!(c.rx, 0.25); // 0.5 * 1.85 capped
        assert_eq!(c.rz, 0.25); // 0.05 * 8 = 0.4 capped
        assert!((c.dz - 0.23).abs() < 1e-12, "dz {}", c.dz); // rising, within the 0.25 cap
    }

    #[test]
    fn descent_stops_at_d_ref() {
        let s = sample((0.0, 0.0, 0.5), (0.0, 0.0, 0.5));
        let c = feedback(&s, &gains(), 0.005);
        assert_eq!(c, Correction::default());
        let mut conv = Convergence::default();
        assert!(!conv.update(&s, &gains(), 0.3));
        assert!(!conv.update(&s, &gains(), 0.3));
        assert!(conv.update(&s, &gains(), 0.3));
        let off = sample((0.0, 0.0, 0.3), (0.0, 0.0, 0.3));
        assert!(!conv.update(&off, &gains(), 0.3));
    }

    #[test]
    fn seated_needs_every_feedback_and_both_sheets() {
        let k = gains();
        let seated = |f1, f2| Seating::of(&sample(f1, f2), &k, 0.3).seated(&k);
        assert!(seated((0.2, 0.3, 0.5), (-0.1, -0.2, 0.5)));
        // One sheet carries the load, the other hangs at rest: d1 + d2 = d_ref, Eq. 4 not met.
        let one = Seating::of(&sample((0.0, 0.0, 0.7), (0.0, 0.0, 0.3)), &k, 0.3);
        assert!(one.dz_mm < 1e-12 && one.one_finger() && !one.seated(&k));
        // Balanced in d but both at rest plus half the margin: not loaded.
        assert!(!seated((0.0, 0.0, 0.32), (0.0, 0.0, 0.32)));
        // Each tilt residual on its own.
        assert!(!seated((0.0, 0.6, 0.5), (0.0, 0.6, 0.5))); // Eq. 1: 1.2
        assert!(!seated((0.6, 0.0, 0.5), (0.6, 0.0, 0.5))); // Eq. 2: 1.2
        assert!(!seated((0.0, 0.6, 0.5), (0.0, -0.6, 0.5))); // Eq. 5: 1.2
        assert!(!seated((0.0, 0.0, 0.56), (0.0, 0.0, 0.44))); // Eq. 4: 0.12
    }

    #[test]
    fn correction_applies_in_the_hand_frame() {
        let c = Correction {
            dx: 1.0,
            dz: -2.0,
            ..Correction::default()
        };
        let p = c.apply(&Pose {
            rz: 90.0,
            ..Pose::at(0.0, 0.0, 10.0)
        });
        assert!((p.y - 1.0).abs() < 1e-9 && p.x.abs() < 1e-9 && (p.z - 8.0).abs() < 1e-9);
        let r = Correction {
            rz: 1.0,
            ..Correction::default()
        }
        .apply(&Pose::default());
        assert!((r.rz + 1.0).abs() < 1e-9);
    }
}
