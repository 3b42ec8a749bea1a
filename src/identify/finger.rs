//! From what the sensors saw to the sheet's constants, with the tip model the simulation uses
//! (`src/sim/hand.rs`): a rigid plate of `finger.tip_size_mm` and `tip_mass_g` hung
//! `tip_hang_mm` below the sheet, turning about the sheet. A tilt DoF rings at
//! ωn = √((k + m·g·h)/J) with J = J_centre + m·h² (the hanging tip is also a pendulum), so
//! k = ωn²·J − m·g·h and the damping c = 2·ζ·ωn·J. The d spring carries a known weight:
//! k_d = W / Δ(d1 + d2), the two sheets sharing it.

use crate::profile::FingerSection;

/// Standard gravity, m/s².
const G: f64 = crate::profile::STANDARD_GRAVITY_MM_S2 / 1000.0;

/// The tilt DoFs of a sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Tilt {
    /// About hand x (the grasp direction's tilt).
    T1,
    /// About hand y (rings on the move-and-stop along x).
    T2,
}

/// Moment of inertia of the tip about the sheet for `tilt`, kg·m².
pub fn inertia(f: &FingerSection, tilt: Tilt) -> f64 {
    let m = f.tip_mass_g * 1e-3;
    let [x, y, z] = f.tip_size_mm.map(|v| v * 1e-3);
    let h = f.tip_hang_mm * 1e-3;
    let centre = match tilt {
        Tilt::T1 => m * (y * y + z * z) / 12.0,
        Tilt::T2 => m * (x * x + z * z) / 12.0,
    };
    centre + m * h * h
}

/// Gravity's restoring torque per radian on the hanging tip, N·m/rad.
pub fn pendulum(f: &FingerSection) -> f64 {
    f.tip_mass_g * 1e-3 * G * f.tip_hang_mm * 1e-3
}

/// Stiffness (N·m/rad) and damping (N·m·s/rad) of `tilt` from its natural frequency and damping
/// ratio.
pub fn tilt_constants(f: &FingerSection, tilt: Tilt, natural_hz: f64, zeta: f64) -> (f64, f64) {
    let j = inertia(f, tilt);
    let wn = std::f64::consts::TAU * natural_hz;
    (wn * wn * j - pendulum(f), 2.0 * zeta * wn * j)
}

/// The d stiffness of one sheet, N/m, from the weight `mass_g` held between the tips lowering
/// d1 + d2 by `drop_mm`.
pub fn d_stiffness(mass_g: f64, drop_mm: f64) -> f64 {
    mass_g * 1e-3 * G / (drop_mm * 1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_tip_rings_where_the_profile_comment_says() {
        let p = crate::profile::Profile::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/profiles/m6-sim.toml"
        ))
        .unwrap();
        let f = p.finger();
        // The profile's comment: J ≈ 2.9e-7 kg·m² for t2.
        assert!((inertia(f, Tilt::T2) - 2.93e-7).abs() < 0.01e-7);
        let (k, c) = (4.6e-3, 8e-6);
        let j = inertia(f, Tilt::T2);
        let wn = ((k + pendulum(f)) / j).sqrt();
        let zeta = c / (2.0 * wn * j);
        let (k2, c2) = tilt_constants(f, Tilt::T2, wn / std::f64::consts::TAU, zeta);
        assert!(
            (k2 - k).abs() < 1e-12 && (c2 - c).abs() < 1e-15,
            "{k2} {c2}"
        );
        // One M6 bolt (4.8 g) on 500 N/m sheets lowers d1 + d2 by 0.094 mm.
        assert!((d_stiffness(4.8, 0.09415) - 500.0).abs() < 0.5);
    }
}
