//! Per-bin class separability (Fisher score) and a band suggestion from it. The paper picked
//! 2–20 Hz by looking at the spectra; this gives the same judgement a number.

use super::CLASSES;

/// Fisher score of every spectrum bin, averaged over channels:
/// F = Σ_c n_c (μ_c − μ)² / Σ_c n_c σ_c². `spectra[i][ch][bin]`, labels `y[i]` ∈ {0, 1, 2}.
pub fn scores(spectra: &[&[Vec<f64>]], y: &[u32]) -> Vec<f64> {
    let Some(first) = spectra.first() else {
        return Vec::new();
    };
    let n_ch = first.len();
    let n_bins = first.first().map_or(0, |s| s.len());
    let mut out = vec![0.0; n_bins];
    for ch in 0..n_ch {
        for (bin, o) in out.iter_mut().enumerate() {
            let mut n = [0.0; CLASSES];
            let mut sum = [0.0; CLASSES];
            let mut sq = [0.0; CLASSES];
            for (s, &k) in spectra.iter().zip(y) {
                let v = s[ch][bin];
                let k = k as usize;
                n[k] += 1.0;
                sum[k] += v;
                sq[k] += v * v;
            }
            let total: f64 = n.iter().sum();
            let mean = sum.iter().sum::<f64>() / total.max(1.0);
            let mut between = 0.0;
            let mut within = 0.0;
            for k in 0..CLASSES {
                if n[k] > 0.0 {
                    let m = sum[k] / n[k];
                    between += n[k] * (m - mean) * (m - mean);
                    within += (sq[k] - n[k] * m * m).max(0.0);
                }
            }
            *o += if within > 1e-15 {
                between / within
            } else {
                0.0
            } / n_ch as f64;
        }
    }
    out
}

/// The contiguous band around the best-separating bin (after a 3-bin moving average) where the
/// smoothed score stays at or above a quarter of its peak. DC is skipped (the mean is removed).
pub fn suggest_band(scores: &[f64], bin_hz: f64) -> [f64; 2] {
    if scores.len() < 3 {
        return [0.0, bin_hz * scores.len().saturating_sub(1) as f64];
    }
    let n = scores.len();
    let smooth: Vec<f64> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(1).max(1);
            let hi = (i + 1).min(n - 1);
            if i == 0 {
                return 0.0;
            }
            scores[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect();
    let (peak, top) =
        smooth
            .iter()
            .enumerate()
            .skip(1)
            .fold(
                (1, f64::NEG_INFINITY),
                |b, (i, &v)| if v > b.1 { (i, v) } else { b },
            );
    let keep = top * 0.25;
    let mut lo = peak;
    while lo > 1 && smooth[lo - 1] >= keep {
        lo -= 1;
    }
    let mut hi = peak;
    while hi + 1 < n && smooth[hi + 1] >= keep {
        hi += 1;
    }
    [lo as f64 * bin_hz, hi as f64 * bin_hz]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separating_bins_score_high_and_make_the_band() {
        // Bins 4..=6 carry the class; the others are identical noise-free + jitter.
        let mut data = Vec::new();
        let mut y = Vec::new();
        for i in 0..30 {
            let k = (i % 3) as u32;
            let jitter = (i as f64 * 0.37).sin() * 0.1;
            let s: Vec<f64> = (0..16)
                .map(|b| {
                    if (4..=6).contains(&b) {
                        k as f64 + jitter
                    } else {
                        1.0 + jitter * (b as f64)
                    }
                })
                .collect();
            data.push(vec![s]);
            y.push(k);
        }
        let refs: Vec<&[Vec<f64>]> = data.iter().map(|d| d.as_slice()).collect();
        let f = scores(&refs, &y);
        assert!(f[5] > 10.0 && f[10] < 1.0, "{f:?}");
        let band = suggest_band(&f, 0.5);
        assert!(
            band[0] >= 1.5 && band[0] <= 2.0 && band[1] >= 3.0 && band[1] <= 3.5,
            "{band:?}"
        );
    }
}
