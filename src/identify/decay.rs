//! The free decay of a ringing channel as a damped sinusoid,
//! x(t) = e^(−σt)·(a·cos ωt + b·sin ωt) + c, fitted by least squares: for each (σ, ω) the
//! amplitudes a, b and the offset c are linear, so only σ and ω are searched — on a grid around
//! the spectrum's peak, then refined by shrinking steps. ω and σ give the natural frequency and
//! the damping ratio; R² says how much of the trace the fit explains.

use crate::estimate::ringing::dominant_hz;
use std::f64::consts::TAU;

/// A fitted free decay.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Decay {
    /// Damped frequency ω/2π, Hz.
    pub damped_hz: f64,
    /// Decay rate σ, 1/s.
    pub sigma: f64,
    /// Undamped natural frequency √(ω² + σ²)/2π, Hz.
    pub natural_hz: f64,
    /// Damping ratio σ/ωn.
    pub zeta: f64,
    /// Amplitude at the first fitted sample, in the channel's unit.
    pub amplitude: f64,
    /// Fraction of the trace's variance the fit explains.
    pub r2: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecayError {
    #[error("{0} samples is too few to fit a decay (at least 16)")]
    TooFew(usize),
    #[error("the trace is flat (amplitude {0:.4}): nothing rang")]
    Flat(f64),
}

/// Least-squares a, b, c for fixed σ, ω, and the residual sum of squares.
fn linear_fit(x: &[f64], dt: f64, sigma: f64, omega: f64) -> ([f64; 3], f64) {
    // Normal equations of the 3 basis functions.
    let mut ata = [[0.0; 3]; 3];
    let mut atb = [0.0; 3];
    let basis = |k: usize| {
        let t = k as f64 * dt;
        let e = (-sigma * t).exp();
        [e * (omega * t).cos(), e * (omega * t).sin(), 1.0]
    };
    for (k, v) in x.iter().enumerate() {
        let f = basis(k);
        for i in 0..3 {
            atb[i] += f[i] * v;
            for j in 0..3 {
                ata[i][j] += f[i] * f[j];
            }
        }
    }
    let p = solve3(ata, atb).unwrap_or([0.0; 3]);
    let ssr = x
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let f = basis(k);
            (v - p[0] * f[0] - p[1] * f[1] - p[2] * f[2]).powi(2)
        })
        .sum();
    (p, ssr)
}

/// Gaussian elimination with partial pivoting on a 3×3 system.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = a[r][c] / a[c][c];
            let pivot = a[c];
            for (v, p) in a[r].iter_mut().zip(pivot).skip(c) {
                *v -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Fit the decay of `x` sampled every `dt` s, its frequency sought in [`lo_hz`, `hi_hz`].
pub fn fit(x: &[f64], dt: f64, lo_hz: f64, hi_hz: f64) -> Result<Decay, DecayError> {
    if x.len() < 16 {
        return Err(DecayError::TooFew(x.len()));
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let sst: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    let spread = x.iter().fold(0f64, |a, v| a.max((v - mean).abs()));
    if sst <= 0.0 || spread < 1e-9 {
        return Err(DecayError::Flat(spread));
    }
    let f0 = dominant_hz(x, dt, lo_hz, hi_hz);
    let span = x.len() as f64 * dt;
    let cost = |s: f64, f: f64| linear_fit(x, dt, s, TAU * f).1;
    // Grid: frequency ±30 % of the peak, decay rate from none to 20 e-folds over the trace.
    let mut best = (0.0, f0, f64::INFINITY);
    for i in 0..=30 {
        let f = f0 * (0.7 + 0.6 * i as f64 / 30.0);
        for j in 0..=40 {
            let s = 20.0 / span * (j as f64 / 40.0).powi(2);
            let c = cost(s, f);
            if c < best.2 {
                best = (s, f, c);
            }
        }
    }
    // Pattern search with shrinking steps.
    let (mut ds, mut df) = (20.0 / span / 40.0, f0 * 0.02);
    for _ in 0..60 {
        let mut moved = false;
        for (s, f) in [
            (best.0 + ds, best.1),
            ((best.0 - ds).max(0.0), best.1),
            (best.0, best.1 + df),
            (best.0, (best.1 - df).max(1e-3)),
        ] {
            let c = cost(s, f);
            if c < best.2 {
                best = (s, f, c);
                moved = true;
            }
        }
        if !moved {
            ds *= 0.5;
            df *= 0.5;
        }
    }
    let (sigma, fd, ssr) = best;
    let omega = TAU * fd;
    let (p, _) = linear_fit(x, dt, sigma, omega);
    let wn = (omega * omega + sigma * sigma).sqrt();
    Ok(Decay {
        damped_hz: fd,
        sigma,
        natural_hz: wn / TAU,
        zeta: sigma / wn,
        amplitude: (p[0] * p[0] + p[1] * p[1]).sqrt(),
        r2: 1.0 - ssr / sst,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clean_decay_is_recovered() {
        let (dt, f, zeta) = (0.005, 18.0, 0.06);
        let wn = TAU * f;
        let wd = wn * (1.0f64 - zeta * zeta).sqrt();
        let x: Vec<f64> = (0..120)
            .map(|k| {
                let t = k as f64 * dt;
                0.3 + 1.2 * (-zeta * wn * t).exp() * (wd * t + 0.4).cos()
            })
            .collect();
        let d = fit(&x, dt, 2.0, 60.0).unwrap();
        assert!((d.natural_hz - f).abs() < 0.01, "{d:?}");
        assert!((d.zeta - zeta).abs() < 1e-3, "{d:?}");
        assert!((d.amplitude - 1.2).abs() < 0.01, "{d:?}");
        assert!(d.r2 > 0.9999, "{d:?}");
    }

    #[test]
    fn noise_lowers_r2_and_a_flat_trace_is_refused() {
        let mut rng = crate::rng::Rng::new(7);
        let x: Vec<f64> = (0..100).map(|_| 0.05 * rng.normal()).collect();
        let d = fit(&x, 0.005, 2.0, 60.0).unwrap();
        assert!(d.r2 < 0.5, "white noise is no decay: {d:?}");
        assert!(matches!(
            fit(&[0.2; 50], 0.005, 2.0, 60.0),
            Err(DecayError::Flat(_))
        ));
        assert_eq!(fit(&[0.2; 5], 0.005, 2.0, 60.0), Err(DecayError::TooFew(5)));
    }
}
