//! 95 % intervals for a campaign's figures, and the paired tests that compare two campaigns run
//! on the same tasks. Pure arithmetic on counts and per-task values; the bootstrap draws from a
//! fixed seed, so the same record always prints the same interval.

use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// The two-sided 95 % normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;
/// The one-sided quantile of 80 % power, for "how many tasks would tell".
pub const Z_POWER80: f64 = 0.841_621_233_572_914_3;
/// Bootstrap resamples: enough that the 2.5 % and 97.5 % percentiles move by well under the
/// interval's own width from one seed to another.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// The bootstrap's seed: a constant, so an interval is a function of the record alone.
const BOOTSTRAP_SEED: u64 = 0x5EED_B007;

/// A closed interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

impl Interval {
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }
}

/// The Wilson score interval of `k` successes in `n` trials (`None` for no trials): unlike the
/// normal approximation it stays inside [0, 1] and is sensible at 0 % and 100 %.
pub fn wilson(k: u64, n: u64) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let (k, n) = (k.min(n) as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    Some(Interval {
        lo: (centre - half).max(0.0),
        hi: (centre + half).min(1.0),
    })
}

/// The percentile bootstrap interval of the mean of `values` (`None` when empty).
pub fn bootstrap_mean(values: &[f64]) -> Option<Interval> {
    let means = bootstrap_means(values.len(), |i| values[i])?;
    Some(percentiles(means))
}

/// The mean difference `b − a` of paired values and its percentile bootstrap interval
/// (resampling pairs, so what the two runs share cancels). `None` when empty or unequal.
pub fn paired_bootstrap_diff(a: &[f64], b: &[f64]) -> Option<(f64, Interval)> {
    if a.len() != b.len() {
        return None;
    }
    let diff = |i: usize| b[i] - a[i];
    let means = bootstrap_means(a.len(), diff)?;
    let mean = (0..a.len()).map(diff).sum::<f64>() / a.len() as f64;
    Some((mean, percentiles(means)))
}

fn bootstrap_means(n: usize, value: impl Fn(usize) -> f64) -> Option<Vec<f64>> {
    if n == 0 {
        return None;
    }
    let mut rng = Rng::new(BOOTSTRAP_SEED ^ n as u64);
    let means = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            (0..n)
                .map(|_| value(rng.below(n as u64) as usize))
                .sum::<f64>()
                / n as f64
        })
        .collect();
    Some(means)
}

fn percentiles(mut means: Vec<f64>) -> Interval {
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((means.len() - 1) as f64 * q).round() as usize];
    Interval {
        lo: at(0.025),
        hi: at(0.975),
    }
}

/// McNemar's exact test on paired successes: `b` tasks only the first run got right, `c` only
/// the second. The two-sided p-value of so uneven a split if both runs were equally good.
pub fn mcnemar_p(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    // P(X ≤ min(b, c)) for X ~ Binomial(n, 1/2), summed in log space (n may be large).
    let ln_half_n = n as f64 * std::f64::consts::LN_2;
    let mut ln_choose = 0.0;
    let mut tail = 0.0;
    for i in 0..=b.min(c) {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_choose - ln_half_n).exp();
    }
    (2.0 * tail).min(1.0)
}

/// Roughly how many paired tasks a McNemar test needs (95 %, two-sided, 80 % power) to detect
/// a success difference of `delta` when a fraction `discordant` of the pairs disagree
/// (Connor's approximation). `None` when it cannot be said (no disagreement seen, or a
/// difference larger than the disagreement allows).
pub fn tasks_to_detect_success(discordant: f64, delta: f64) -> Option<u64> {
    let delta = delta.abs();
    if !(discordant > 0.0 && delta > 0.0 && delta * delta < discordant) {
        return None;
    }
    let n = (Z95 * discordant.sqrt() + Z_POWER80 * (discordant - delta * delta).sqrt()).powi(2)
        / (delta * delta);
    Some(n.ceil() as u64)
}

/// Roughly how many paired tasks detect a mean difference of `delta` (95 %, 80 % power) when the
/// per-task differences have standard deviation `sd`. `None` when `sd` or `delta` is zero.
pub fn tasks_to_detect_mean(sd: f64, delta: f64) -> Option<u64> {
    let delta = delta.abs();
    if !(sd > 0.0 && delta > 0.0 && sd.is_finite()) {
        return None;
    }
    Some((((Z95 + Z_POWER80) * sd / delta).powi(2)).ceil() as u64)
}

/// The sample standard deviation (`None` for fewer than two values).
pub fn std_dev(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
    Some((ss / (n - 1.0)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_textbook_values_and_stays_in_the_unit_interval() {
        // 95 of 100: Wilson gives [0.888, 0.978] (Newcombe 1998's method 3 table).
        let w = wilson(95, 100).unwrap();
        assert!(
            (w.lo - 0.8883).abs() < 5e-4 && (w.hi - 0.9785).abs() < 5e-4,
            "{w:?}"
        );
        let all = wilson(200, 200).unwrap();
        assert_eq!(all.hi, 1.0);
        assert!((all.lo - 0.9812).abs() < 5e-4, "{all:?}");
        assert_eq!(wilson(0, 10).unwrap().lo, 0.0);
        assert!(wilson(0, 0).is_none());
    }

    #[test]
    fn the_bootstrap_brackets_the_mean_and_is_the_same_every_time() {
        let v: Vec<f64> = (0..200).map(|i| 10.0 + (i % 7) as f64).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let a = bootstrap_mean(&v).unwrap();
        assert!(
            a.contains(mean) && a.hi - a.lo < 1.0 && a.hi - a.lo > 0.1,
            "{a:?}"
        );
        assert_eq!(Some(a), bootstrap_mean(&v));
        let same = vec![3.0; 20];
        assert_eq!(
            bootstrap_mean(&same).unwrap(),
            Interval { lo: 3.0, hi: 3.0 }
        );
        assert!(bootstrap_mean(&[]).is_none());
    }

    #[test]
    fn paired_differences_cancel_what_the_runs_share() {
        // Large spread between tasks, a constant +0.5 s in the second run.
        let a: Vec<f64> = (0..50).map(|i| 5.0 + (i * 37 % 11) as f64).collect();
        let b: Vec<f64> = a.iter().map(|x| x + 0.5).collect();
        let (d, i) = paired_bootstrap_diff(&a, &b).unwrap();
        assert!(
            (d - 0.5).abs() < 1e-12 && i.lo > 0.49 && i.hi < 0.51,
            "{d} {i:?}"
        );
        assert!(paired_bootstrap_diff(&a, &b[1..]).is_none());
    }

    #[test]
    fn mcnemar_is_the_exact_binomial_tail() {
        assert_eq!(mcnemar_p(0, 0), 1.0);
        assert_eq!(mcnemar_p(3, 3), 1.0);
        // 0 of 6 discordant pairs one way: 2 · 0.5^6 = 0.03125.
        assert!((mcnemar_p(0, 6) - 0.03125).abs() < 1e-12);
        // 1 vs 9: 2 · (1 + 10) / 1024.
        assert!((mcnemar_p(9, 1) - 22.0 / 1024.0).abs() < 1e-12);
        assert!(mcnemar_p(400, 420) > 0.4);
    }

    #[test]
    fn sample_sizes_grow_as_the_difference_shrinks() {
        let big = tasks_to_detect_success(0.1, 0.05).unwrap();
        let small = tasks_to_detect_success(0.1, 0.02).unwrap();
        assert!(small > big && big > 20, "{big} {small}");
        assert!(tasks_to_detect_success(0.0, 0.05).is_none());
        assert_eq!(tasks_to_detect_mean(2.0, 1.0), Some(32));
        assert!(tasks_to_detect_mean(0.0, 1.0).is_none());
        assert_eq!(std_dev(&[1.0, 3.0]), Some(2f64.sqrt()));
    }
}
