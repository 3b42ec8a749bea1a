//! Magnitude spectrum of one trace channel for display (mean removed, Hann window), so the
//! technician sees where the ringing sits relative to the feature band.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// (frequency Hz, amplitude) up to Nyquist; amplitude in the channel's unit (a pure sine of
/// amplitude A reads ≈ A at its frequency).
pub fn amplitude_spectrum(x: &[f64], period_s: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 4 || period_s <= 0.0 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
        .collect();
    let wsum: f64 = w.iter().sum();
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .zip(&w)
        .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = 1.0 / (n as f64 * period_s);
    (0..=n / 2)
        .map(|k| (k as f64 * df, 2.0 * buf[k].norm() / wsum))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_peaks_at_its_frequency() {
        let period = 0.005;
        let x: Vec<f64> = (0..400)
            .map(|i| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * 10.0 * i as f64 * period).sin())
            .collect();
        let s = amplitude_spectrum(&x, period);
        let (f, a) = s
            .iter()
            .copied()
            .fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m });
        assert!((f - 10.0).abs() < 0.6, "peak at {f}");
        assert!((a - 0.5).abs() < 0.05, "amplitude {a}");
    }
}
