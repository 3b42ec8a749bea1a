//! Direct-DFT measures of a ringing trace at any frequency (finer than the FFT bins): used to
//! tabulate and test the simulated ringing (`ffpick sim ringing`, the physical checks), and the
//! ringing window they read: t2 over the first [`RINGING_S`] after the hand stopped.

use crate::profile::MoveStopSection;
use crate::trace::Trace;
use crate::trapezoid::Trapezoid;

/// Length of the ringing analysed after the stop, s.
pub const RINGING_S: f64 = 0.6;

/// Time from a move-and-stop trace's start at which the hand has stopped: the end of the
/// trapezoid plus 30 ms of tracking lag.
pub fn stop_time(m: &MoveStopSection) -> f64 {
    Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2).duration() + 0.03
}

/// Mean of t21 and t22 per sample (both fingers ring together on the move).
pub fn t2(trace: &Trace) -> Vec<f64> {
    trace.rows.iter().map(|r| 0.5 * (r[2] + r[3])).collect()
}

/// The mean t2 over the first [`RINGING_S`] after the stop of the move-and-stop `m` that
/// recorded `trace`.
pub fn after_stop(m: &MoveStopSection, trace: &Trace) -> Vec<f64> {
    let Some(&start) = trace.t.first() else {
        return Vec::new();
    };
    let t0 = start + stop_time(m);
    t2(trace)
        .into_iter()
        .zip(&trace.t)
        .filter(|(_, t)| **t >= t0 && **t < t0 + RINGING_S)
        .map(|(v, _)| v)
        .collect()
}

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
