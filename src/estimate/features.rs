//! Band features of a move-and-stop trace (paper §III-E.2): per chosen channel remove the mean,
//! window, take the single-sided amplitude spectrum and keep the bins inside the band.
//!
//! The spectrum is amplitude-normalised (divided by half the window's sum), so a sinusoid of
//! amplitude A that falls on a bin reads A in that bin whatever the window or the length: the
//! numbers on a plot are degrees of tilt, not FFT units.

use super::EstimateError;
use crate::profile::{Profile, Window};
use crate::sensor::{CHANNELS, channel_index};
use crate::trace::Trace;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Everything that fixes the meaning of a feature vector; stored in the model so a trace recorded
/// differently is refused instead of mispredicted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    /// Channel names, in feature order.
    pub channels: Vec<String>,
    pub band_hz: [f64; 2],
    pub window: Window,
    /// Samples in the recorded window.
    pub window_len: usize,
    pub sample_rate_hz: f64,
}

impl FeatureSpec {
    /// The spec a profile asks for: its estimator band and channels, its move-and-stop window and
    /// its sensor rate.
    pub fn from_profile(profile: &Profile) -> Result<FeatureSpec, EstimateError> {
        let e = profile.estimator();
        let spec = FeatureSpec {
            channels: e.channels.clone(),
            band_hz: e.band_hz,
            window: e.window,
            window_len: crate::movestop::window_len(profile.move_stop(), profile.period_s()),
            sample_rate_hz: 1.0 / profile.period_s(),
        };
        spec.check()?;
        Ok(spec)
    }

    fn check(&self) -> Result<(), EstimateError> {
        if self.window_len < 8 {
            return Err(EstimateError::Spec(format!(
                "a window of {} samples is too short for a spectrum",
                self.window_len
            )));
        }
        if let Some(bad) = self.channels.iter().find(|c| channel_index(c).is_none()) {
            return Err(EstimateError::Spec(format!(
                "unknown channel {bad:?} (expected one of {})",
                CHANNELS.join(", ")
            )));
        }
        if self.channels.is_empty() {
            return Err(EstimateError::Spec("no channels chosen".into()));
        }
        let b = self.bins();
        if b.is_empty() {
            return Err(EstimateError::Spec(format!(
                "band {}–{} Hz holds no bin of a {}-sample window at {} Hz (bin width {:.3} Hz)",
                self.band_hz[0],
                self.band_hz[1],
                self.window_len,
                self.sample_rate_hz,
                self.bin_hz()
            )));
        }
        Ok(())
    }

    /// Width of one spectrum bin, Hz.
    pub fn bin_hz(&self) -> f64 {
        self.sample_rate_hz / self.window_len as f64
    }

    /// Bins of the single-sided spectrum (0 ..= n/2).
    pub fn spectrum_len(&self) -> usize {
        self.window_len / 2 + 1
    }

    /// Bins whose centre frequency lies inside the band (both ends included).
    pub fn bins(&self) -> std::ops::Range<usize> {
        bins_in(self.band_hz, self.bin_hz(), self.spectrum_len())
    }

    pub fn n_features(&self) -> usize {
        self.channels.len() * self.bins().len()
    }

    pub(crate) fn channel_indices(&self) -> Vec<usize> {
        self.channels
            .iter()
            .filter_map(|c| channel_index(c))
            .collect()
    }
}

/// Bins with centre frequency in `band` (inclusive), for a spectrum of `len` bins `df` apart.
pub fn bins_in(band: [f64; 2], df: f64, len: usize) -> std::ops::Range<usize> {
    // A small tolerance so a band edge that equals a bin centre keeps that bin.
    let lo = ((band[0] / df) - 1e-9).ceil().max(0.0) as usize;
    // `as usize` saturates, so a huge (or infinite) band edge from a model file must not +1 past it.
    let hi = (((band[1] / df) + 1e-9).floor() as usize)
        .saturating_add(1)
        .min(len);
    lo.min(hi)..hi
}

/// A reusable FFT plan and window for one spec: extraction allocates only the output.
#[derive(Clone)]
pub struct FeatureExtractor {
    spec: FeatureSpec,
    channels: Vec<usize>,
    fft: Arc<dyn Fft<f64>>,
    window: Vec<f64>,
    /// 2 / Σw: turns |X_k| into the amplitude of a sinusoid on bin k.
    scale: f64,
}

impl std::fmt::Debug for FeatureExtractor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FeatureExtractor")
            .field("spec", &self.spec)
            .finish_non_exhaustive()
    }
}

impl FeatureExtractor {
    pub fn new(spec: &FeatureSpec) -> Result<FeatureExtractor, EstimateError> {
        spec.check()?;
        let n = spec.window_len;
        let window = window_coefficients(spec.window, n);
        let sum: f64 = window.iter().sum();
        Ok(FeatureExtractor {
            channels: spec.channel_indices(),
            spec: spec.clone(),
            fft: FftPlanner::new().plan_fft_forward(n),
            window,
            scale: 2.0 / sum,
        })
    }

    pub fn spec(&self) -> &FeatureSpec {
        &self.spec
    }

    /// Single-sided amplitude spectrum (bins 0 ..= n/2) of one signal of exactly `window_len`
    /// samples, after removing its mean.
    pub fn amplitude_spectrum(&self, x: &[f64]) -> Result<Vec<f64>, EstimateError> {
        let n = self.spec.window_len;
        if x.len() != n {
            return Err(EstimateError::Trace(format!(
                "{} samples, but the model expects a window of {n}",
                x.len()
            )));
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        let mut buf: Vec<Complex<f64>> = x
            .iter()
            .zip(&self.window)
            .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
            .collect();
        self.fft.process(&mut buf);
        let half = n / 2;
        Ok(buf[..=half]
            .iter()
            .enumerate()
            .map(|(k, z)| {
                // DC and (for even n) Nyquist have no mirror image to fold in.
                let fold = if k == 0 || (n.is_multiple_of(2) && k == half) {
                    0.5
                } else {
                    1.0
                };
                z.norm() * self.scale * fold
            })
            .collect())
    }

    /// Full spectra of the chosen channels, in spec order.
    pub fn spectra(&self, trace: &Trace) -> Result<Vec<Vec<f64>>, EstimateError> {
        self.check_trace(trace)?;
        self.channels
            .iter()
            .map(|&c| self.amplitude_spectrum(&trace.channel(c)))
            .collect()
    }

    /// The feature vector: the band bins of each chosen channel, channel after channel.
    pub fn extract(&self, trace: &Trace) -> Result<Vec<f64>, EstimateError> {
        let bins = self.spec.bins();
        let mut out = Vec::with_capacity(self.spec.n_features());
        for s in self.spectra(trace)? {
            out.extend_from_slice(&s[bins.clone()]);
        }
        Ok(out)
    }

    fn check_trace(&self, trace: &Trace) -> Result<(), EstimateError> {
        let n = self.spec.window_len;
        if trace.len() != n {
            return Err(EstimateError::Trace(format!(
                "the trace has {} samples but the model expects a move-and-stop window of {n} \
                 ({:.2} s at {} Hz)",
                trace.len(),
                n as f64 / self.spec.sample_rate_hz,
                self.spec.sample_rate_hz
            )));
        }
        if trace.period_s.is_nan() || trace.period_s <= 0.0 {
            return Err(EstimateError::Trace(format!(
                "the trace has no valid sample period ({})",
                trace.period_s
            )));
        }
        let rate = 1.0 / trace.period_s;
        // 1 %: a real link's measured period jitters; a different sensor rate is far outside.
        if (rate - self.spec.sample_rate_hz).abs() > 0.01 * self.spec.sample_rate_hz {
            return Err(EstimateError::Trace(format!(
                "the trace was sampled at {rate:.1} Hz but the model expects {} Hz",
                self.spec.sample_rate_hz
            )));
        }
        if trace.rows.iter().flatten().any(|v| !v.is_finite()) {
            return Err(EstimateError::Trace(
                "the trace holds non-finite values".into(),
            ));
        }
        Ok(())
    }
}

/// Periodic window coefficients (the periodic Hann sums to exactly n/2).
pub fn window_coefficients(window: Window, n: usize) -> Vec<f64> {
    match window {
        Window::Rect => vec![1.0; n],
        Window::Hann => (0..n)
            .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(window: Window) -> FeatureSpec {
        FeatureSpec {
            channels: vec!["t21".into(), "t22".into()],
            band_hz: [2.0, 20.0],
            window,
            window_len: 320,
            sample_rate_hz: 200.0,
        }
    }

    #[test]
    fn band_bins_include_both_edges() {
        let s = spec(Window::Hann);
        // 0.625 Hz bins: 2 Hz lies between bins 3 and 4, 20 Hz is bin 32 exactly.
        assert_eq!(s.bins(), 4..33);
        assert_eq!(s.n_features(), 2 * 29);
        assert_eq!(bins_in([0.0, 1000.0], 1.0, 10), 0..10);
        assert!(bins_in([3.1, 3.2], 1.0, 10).is_empty());
        // A band edge read from a file may be as large as an f64 gets.
        assert_eq!(bins_in([2.0, 1e300], 1.0, 10), 2..10);
        assert_eq!(bins_in([2.0, f64::INFINITY], 1.0, 10), 2..10);
    }

    #[test]
    fn short_traces_and_other_rates_are_refused() {
        let ex = FeatureExtractor::new(&spec(Window::Hann)).unwrap();
        let mut tr = Trace::new(0.005);
        tr.t = (0..100).map(|k| k as f64 * 0.005).collect();
        tr.rows = vec![[0.0; 6]; 100];
        let e = ex.extract(&tr).unwrap_err().to_string();
        assert!(e.contains("100 samples") && e.contains("320"), "{e}");
        tr.t = (0..320).map(|k| k as f64 * 0.01).collect();
        tr.rows = vec![[0.0; 6]; 320];
        tr.period_s = 0.01;
        let e = ex.extract(&tr).unwrap_err().to_string();
        assert!(e.contains("100.0 Hz"), "{e}");
    }
}
