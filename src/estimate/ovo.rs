//! One-vs-one RBF SVM voting over the classes 0, 1, 2 (as libsvm does), built on linfa-svm's
//! binary `Svm<f64, bool>`.
//!
//! linfa's one-vs-rest `MultiClassModel` holds boxed closures and cannot be saved, so each pair's
//! machine is reduced to what its decision function needs — support vectors, signed
//! coefficients, rho — and evaluated here: f(x) = Σ αᵢ·exp(−γ‖sᵢ − x‖²) − ρ, class `a` when
//! f ≥ 0. linfa's `gaussian_kernel(eps)` computes exp(−‖x − x′‖²/eps), so it is trained with
//! eps = 1/γ. A test checks this evaluation against linfa's own.

use super::EstimateError;
use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// Number of classes: 0, 1 and "2 or more" bolts.
pub const CLASSES: usize = 3;

/// One pairwise machine: `classes[0]` wins when the decision value is ≥ 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairSvm {
    pub classes: [u32; 2],
    pub support: Vec<Vec<f64>>,
    /// Signed dual coefficients (αᵢ·yᵢ), one per support vector.
    pub coef: Vec<f64>,
    pub rho: f64,
}

impl PairSvm {
    pub fn decision(&self, x: &[f64], gamma: f64) -> f64 {
        let mut sum = 0.0;
        for (s, a) in self.support.iter().zip(&self.coef) {
            let d2: f64 = s.iter().zip(x).map(|(p, q)| (p - q) * (p - q)).sum();
            sum += a * (-gamma * d2).exp();
        }
        sum - self.rho
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ovo {
    pub c: f64,
    pub gamma: f64,
    pub pairs: Vec<PairSvm>,
}

/// Votes and the class they elect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vote {
    pub class: u32,
    pub votes: [u32; CLASSES],
    /// Per class, the summed |decision| of the pairs it won; breaks a 1-1-1 tie.
    pub margin: [f64; CLASSES],
}

impl Ovo {
    /// Fit the three pairwise machines on standardised rows `x` with labels `y` ∈ {0, 1, 2}.
    /// Every class needs at least one sample.
    pub fn fit(x: &[Vec<f64>], y: &[u32], c: f64, gamma: f64) -> Result<Ovo, EstimateError> {
        if !(c > 0.0 && gamma > 0.0 && c.is_finite() && gamma.is_finite()) {
            return Err(EstimateError::Train(format!(
                "C and gamma must be positive (C = {c}, gamma = {gamma})"
            )));
        }
        let mut pairs = Vec::new();
        for a in 0..CLASSES as u32 {
            for b in a + 1..CLASSES as u32 {
                pairs.push(fit_pair(x, y, [a, b], c, gamma)?.0);
            }
        }
        Ok(Ovo { c, gamma, pairs })
    }

    pub fn vote(&self, x: &[f64]) -> Vote {
        let mut votes = [0u32; CLASSES];
        let mut margin = [0.0; CLASSES];
        for p in &self.pairs {
            let f = p.decision(x, self.gamma);
            let winner = if f >= 0.0 { p.classes[0] } else { p.classes[1] } as usize;
            votes[winner] += 1;
            margin[winner] += f.abs();
        }
        let mut class = 0;
        for k in 1..CLASSES {
            if votes[k] > votes[class] || (votes[k] == votes[class] && margin[k] > margin[class]) {
                class = k;
            }
        }
        Vote {
            class: class as u32,
            votes,
            margin,
        }
    }

    pub fn n_support(&self) -> usize {
        self.pairs.iter().map(|p| p.support.len()).sum()
    }
}

/// Train one pair with linfa and extract its decision function; also returns linfa's machine so
/// tests can compare the two evaluations.
pub(crate) fn fit_pair(
    x: &[Vec<f64>],
    y: &[u32],
    classes: [u32; 2],
    c: f64,
    gamma: f64,
) -> Result<(PairSvm, Svm<f64, bool>), EstimateError> {
    let idx: Vec<usize> = (0..y.len()).filter(|&i| classes.contains(&y[i])).collect();
    for k in classes {
        if !idx.iter().any(|&i| y[i] == k) {
            return Err(EstimateError::Train(format!(
                "class {k} has no training samples"
            )));
        }
    }
    let d = x[idx[0]].len();
    let mut records = Array2::<f64>::zeros((idx.len(), d));
    for (r, &i) in idx.iter().enumerate() {
        if x[i].len() != d {
            return Err(EstimateError::Train("feature rows differ in length".into()));
        }
        for (j, v) in x[i].iter().enumerate() {
            records[[r, j]] = *v;
        }
    }
    let targets: Array1<bool> = idx.iter().map(|&i| y[i] == classes[0]).collect();
    let dataset = linfa::Dataset::new(records.clone(), targets);
    let svm: Svm<f64, bool> = Svm::<f64, bool>::params()
        .pos_neg_weights(c, c)
        .gaussian_kernel(1.0 / gamma)
        .fit(&dataset)
        .map_err(|e| EstimateError::Train(format!("SVM {}-vs-{}: {e}", classes[0], classes[1])))?;
    // linfa keeps one α per training row, in row order, and treats |α| ≤ 100·ε as zero.
    let threshold = 100.0 * f64::EPSILON;
    let mut support = Vec::new();
    let mut coef = Vec::new();
    for (r, a) in svm.alpha.iter().enumerate() {
        if a.abs() > threshold {
            support.push(records.row(r).to_vec());
            coef.push(*a);
        }
    }
    let pair = PairSvm {
        classes,
        support,
        coef,
        rho: svm.rho,
    };
    Ok((pair, svm))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn own_decision_function_matches_linfa() {
        let mut rng = Rng::new(5);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..40 {
            let k = (i % 2) as u32;
            let off = if k == 0 { -1.0 } else { 1.0 };
            x.push(vec![off + rng.normal(), rng.normal(), 0.5 * rng.normal()]);
            y.push(k);
        }
        let (pair, svm) = fit_pair(&x, &y, [0, 1], 3.0, 0.4).unwrap();
        assert!(!pair.support.is_empty());
        for _ in 0..20 {
            let q = Array1::from(vec![rng.normal(), rng.normal(), rng.normal()]);
            let theirs = svm.weighted_sum(&q) - svm.rho;
            let ours = pair.decision(q.as_slice().unwrap(), 0.4);
            assert!((theirs - ours).abs() < 1e-9, "{theirs} vs {ours}");
            assert_eq!(svm.predict(q.view()), ours >= 0.0);
        }
    }

    #[test]
    fn missing_class_is_an_error() {
        let x = vec![vec![0.0], vec![1.0]];
        let e = Ovo::fit(&x, &[0, 1], 1.0, 1.0).unwrap_err().to_string();
        assert!(e.contains("class 2"), "{e}");
    }
}
