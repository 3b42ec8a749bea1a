//! Direct-DFT measures of a ringing trace at any frequency (finer than the FFT bins): used to
//! tabulate and test the simulated ringing (`ffpick sim ringing`, the physical checks).

/// Power of `x` (mean removed, rectangular window: the ringing decays from the window's start,
/// where a Hann window would weigh it down) at frequency `f`, by a direct DFT.
pub fn power_at(x: &[f64], dt: f64, f: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let a = std::f64::consts::TAU * f * k as f64 * dt;
        re += (v - mean) * a.cos();
        im -= (v - mean) * a.sin();
    }
    re * re + im * im
}

/// Frequency of the largest spectral peak in [lo, hi] Hz, scanned at 0.05 Hz.
pub fn dominant_hz(x: &[f64], dt: f64, lo: f64, hi: f64) -> f64 {
    let mut best = (lo, -1.0);
    let mut f = lo;
    while f <= hi {
        let p = power_at(x, dt, f);
        if p > best.1 {
            best = (f, p);
        }
        f += 0.05;
    }
    best.0
}

/// Spectral energy in [lo, hi] Hz at 0.25 Hz steps.
pub fn band_energy(x: &[f64], dt: f64, lo: f64, hi: f64) -> f64 {
    let mut e = 0.0;
    let mut f = lo;
    while f <= hi {
        e += power_at(x, dt, f);
        f += 0.25;
    }
    e
}
