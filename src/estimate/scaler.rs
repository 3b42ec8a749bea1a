//! Per-feature standardisation, fitted on the training set only and stored with the model.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    pub mean: Vec<f64>,
    /// Population standard deviation; a constant feature gets 1 so it maps to 0, not NaN.
    pub std: Vec<f64>,
}

impl Scaler {
    /// Fit on rows of equal length (at least one row).
    pub fn fit(rows: &[&[f64]]) -> Scaler {
        let d = rows.first().map_or(0, |r| r.len());
        let n = rows.len().max(1) as f64;
        let mut mean = vec![0.0; d];
        for r in rows {
            for (m, v) in mean.iter_mut().zip(r.iter()) {
                *m += v / n;
            }
        }
        let mut var = vec![0.0; d];
        for r in rows {
            for ((s, v), m) in var.iter_mut().zip(r.iter()).zip(&mean) {
                *s += (v - m) * (v - m) / n;
            }
        }
        let std = var
            .into_iter()
            .map(|v| {
                let s = v.sqrt();
                if s > 1e-12 { s } else { 1.0 }
            })
            .collect();
        Scaler { mean, std }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    pub fn transform(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.mean.iter().zip(&self.std))
            .map(|(v, (m, s))| (v - m) / s)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardises_and_survives_constant_features() {
        let a = [1.0, 5.0];
        let b = [3.0, 5.0];
        let s = Scaler::fit(&[&a, &b]);
        assert_eq!(s.transform(&a), vec![-1.0, 0.0]);
        assert_eq!(s.transform(&b), vec![1.0, 0.0]);
    }
}
