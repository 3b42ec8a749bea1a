//! Training (paper §III-E.4): seeded stratified split (75/25 by default), standardise on the
//! training part, fit the one-vs-one SVM, score on the held-out part; stratified k-fold
//! cross-validation; optional grid search of C and gamma; a Fisher-score band suggestion.

use super::fisher;
use super::{CLASSES, EstimateError, FeatureExtractor, FeatureSpec, LabelledTrace, Model, Ovo};
use super::{Origin, Scaler, Vote, plausible};
use crate::profile::Profile;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// Grid of `--search` (libsvm's grid.py uses the same log-spaced idea).
pub const C_GRID: [f64; 5] = [0.1, 1.0, 10.0, 100.0, 1000.0];
pub const GAMMA_GRID: [f64; 7] = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0];

/// What `ffpick train` reports; `--json` prints it as is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// Accuracy of the saved model on the held-out test split.
    pub test_accuracy: f64,
    /// Stratified k-fold accuracy over the whole dataset with the chosen C and gamma. After
    /// `--search` it is mildly optimistic: the search itself used CV on the training split.
    pub cv_accuracy: f64,
    /// Test-split confusion matrix: row = true count, column = predicted count (paper Fig. 14).
    pub confusion: [[u32; CLASSES]; CLASSES],
    /// Per-class recall on the test split (NaN-free: a class absent from the test split reads 0).
    pub recall: [f64; CLASSES],
    pub c: f64,
    pub gamma: f64,
    /// The band the features used.
    pub band_hz: [f64; 2],
    /// The contiguous band where the classes separate best (Fisher score), for a human to weigh.
    pub suggested_band_hz: [f64; 2],
    pub n_train: usize,
    pub n_test: usize,
    pub cv_folds: u32,
    pub searched: bool,
    /// Samples per class in the whole dataset.
    pub per_class: [u32; CLASSES],
    pub n_support: usize,
    /// Accuracy on the held-out picked samples (whole pick seeds kept out of training), the
    /// figure that predicts the pipeline; `None` without held-out picked samples.
    #[serde(default)]
    pub picked_accuracy: Option<f64>,
    /// Confusion matrix of the held-out picked samples (rows: true count).
    #[serde(default)]
    pub picked_confusion: Option<[[u32; CLASSES]; CLASSES]>,
    /// Picked samples used in training and held out.
    #[serde(default)]
    pub n_picked_train: usize,
    #[serde(default)]
    pub n_picked_test: usize,
}

/// Stream of the picked samples' split under `estimator.split_seed`.
const PICKED_SPLIT: u64 = 0x5049_434B_4544; // "PICKED"

/// Whether a picked sample with this pick seed is held out: whole seeds go to one side, so the
/// attempts of one pick task never sit on both; about `1 − fraction` of the seeds are held out.
pub fn picked_held_out(seed: u64, fraction: f64, split_seed: u64) -> bool {
    let u = (Rng::derive(split_seed ^ PICKED_SPLIT, seed) >> 11) as f64 / (1u64 << 53) as f64;
    u >= fraction
}

/// Class of a held count: 0, 1, or 2 for "two or more".
pub fn class_of(count: u32) -> u32 {
    count.min(CLASSES as u32 - 1)
}

/// Fewest usable samples per class worth training on: below it a model reports 100 % on a
/// handful of samples and means nothing (the paper's plan has 20 per class).
pub const MIN_PER_CLASS: u32 = 5;

/// The dataset as features: class labels, per-class counts, the band features and the spectra
/// (kept for the Fisher-score band suggestion).
struct Featurized {
    y: Vec<u32>,
    per_class: [u32; CLASSES],
    x: Vec<Vec<f64>>,
    spectra: Vec<Vec<Vec<f64>>>,
}

/// Which samples train and which score: staged ones split per class, picked ones whole seeds.
struct Split {
    train_idx: Vec<usize>,
    test_idx: Vec<usize>,
    picked_test: Vec<usize>,
    n_picked_train: usize,
}

/// How the fitted model does on the held-out parts.
struct Scores {
    confusion: [[u32; CLASSES]; CLASSES],
    test_accuracy: f64,
    recall: [f64; CLASSES],
    picked_confusion: Option<[[u32; CLASSES]; CLASSES]>,
    picked_accuracy: Option<f64>,
}

/// Train on `samples` with the profile's estimator section; `search` grid-searches C and gamma by
/// cross-validation on the training split. The returned model is the one fitted on the training
/// split, so the reported test accuracy is the saved model's.
///
/// Staged (and placed) samples are split per class as the paper does; picked samples are split
/// by pick seed ([`picked_held_out`]). Training uses both training parts; the staged test split
/// gives `test_accuracy`, the held-out picked part `picked_accuracy`. With picked samples in the
/// training part, `search` scores a grid point by its cross-validated accuracy on those alone.
/// A sample with a reading no TK-01 can give ([`plausible::Bounds::check_trace`]) is refused by name.
pub fn train(
    samples: &[LabelledTrace],
    profile: &Profile,
    search: bool,
) -> Result<(Model, TrainReport), EstimateError> {
    let est = profile.estimator();
    let spec = FeatureSpec::from_profile(profile)?;
    let f = featurize(samples, profile, &spec)?;
    let sp = split(samples, &f.y, est.train_fraction, est.split_seed)?;
    let folds = est
        .cv_folds
        .min(*f.per_class.iter().min().unwrap_or(&2))
        .max(2);
    let picked: Vec<bool> = samples.iter().map(|s| s.origin == Origin::Picked).collect();
    let (c, gamma) = if search {
        let score_picked = sp.n_picked_train > 0;
        grid_search(&f.x, &f.y, &sp.train_idx, folds, est.split_seed, &|i| {
            !score_picked || picked[i]
        })?
    } else {
        (est.c, est.gamma)
    };
    let (scaler, svm) = fit(&f.x, &f.y, &sp.train_idx, c, gamma)?;
    let scores = evaluate(&scaler, &svm, &f, &sp);
    let all: Vec<usize> = (0..f.y.len()).collect();
    let cv_accuracy = cross_validate(&f.x, &f.y, &all, folds, est.split_seed, c, gamma, &|_| true)?;
    let train_spectra: Vec<&[Vec<f64>]> = sp
        .train_idx
        .iter()
        .map(|&i| f.spectra[i].as_slice())
        .collect();
    let train_y: Vec<u32> = sp.train_idx.iter().map(|&i| f.y[i]).collect();
    let fisher_scores = fisher::scores(&train_spectra, &train_y);
    let suggested_band_hz = fisher::suggest_band(&fisher_scores, spec.bin_hz());

    let mut trained = [0u32; CLASSES];
    for &i in &sp.train_idx {
        trained[f.y[i] as usize] += 1;
    }
    let n_support = svm.n_support();
    let model = Model::new(profile, spec.clone(), scaler, svm, trained);
    let report = TrainReport {
        test_accuracy: scores.test_accuracy,
        cv_accuracy,
        confusion: scores.confusion,
        recall: scores.recall,
        c,
        gamma,
        band_hz: spec.band_hz,
        suggested_band_hz,
        n_train: sp.train_idx.len(),
        n_test: sp.test_idx.len(),
        cv_folds: folds,
        searched: search,
        per_class: f.per_class,
        n_support,
        picked_accuracy: scores.picked_accuracy,
        picked_confusion: scores.picked_confusion,
        n_picked_train: sp.n_picked_train,
        n_picked_test: sp.picked_test.len(),
    };
    tracing::info!(
        test_accuracy = report.test_accuracy,
        picked_accuracy = report.picked_accuracy,
        cv_accuracy,
        c,
        gamma,
        n_support,
        "trained count estimator"
    );
    Ok((model, report))
}

/// Labels and band features of every sample; refuses too few samples per class and any sample
/// whose readings or features are not plausible, naming it.
fn featurize(
    samples: &[LabelledTrace],
    profile: &Profile,
    spec: &FeatureSpec,
) -> Result<Featurized, EstimateError> {
    let ex = FeatureExtractor::new(spec)?;
    let bins = spec.bins();
    let y: Vec<u32> = samples.iter().map(|s| class_of(s.count)).collect();
    let mut per_class = [0u32; CLASSES];
    for &k in &y {
        per_class[k as usize] += 1;
    }
    if let Some(k) = per_class.iter().position(|&n| n < MIN_PER_CLASS) {
        return Err(EstimateError::Train(format!(
            "class {k} has {} usable samples; every class needs at least {MIN_PER_CLASS} \
             (0, 1, 2 bolts: {:?}); nothing was trained",
            per_class[k], per_class
        )));
    }
    let bounds = plausible::Bounds::from_sensor(profile.sensor());
    let mut spectra = Vec::with_capacity(samples.len());
    let mut x = Vec::with_capacity(samples.len());
    for (i, s) in samples.iter().enumerate() {
        let named = |e: String| {
            EstimateError::Train(format!(
                "sample {} ({}): {e}; nothing was trained",
                i + 1,
                s.file
            ))
        };
        bounds.check_trace(&s.trace).map_err(named)?;
        let sp = ex
            .spectra(&s.trace)
            .map_err(|e| EstimateError::Train(format!("sample {} ({}): {e}", i + 1, s.file)))?;
        let mut f = Vec::with_capacity(spec.n_features());
        for ch in &sp {
            f.extend_from_slice(&ch[bins.clone()]);
        }
        plausible::check_features(&f).map_err(named)?;
        x.push(f);
        spectra.push(sp);
    }
    Ok(Featurized {
        y,
        per_class,
        x,
        spectra,
    })
}

/// The train/test split: staged samples per class ([`stratified_split`]), picked samples by
/// whole pick seed ([`picked_held_out`]); every class must keep a training sample.
fn split(
    samples: &[LabelledTrace],
    y: &[u32],
    fraction: f64,
    split_seed: u64,
) -> Result<Split, EstimateError> {
    let picked: Vec<bool> = samples.iter().map(|s| s.origin == Origin::Picked).collect();
    let staged: Vec<usize> = (0..y.len()).filter(|&i| !picked[i]).collect();
    let staged_y: Vec<u32> = staged.iter().map(|&i| y[i]).collect();
    let (tr, te) = stratified_split(&staged_y, fraction, split_seed);
    let mut train_idx: Vec<usize> = tr.iter().map(|&j| staged[j]).collect();
    let test_idx: Vec<usize> = te.iter().map(|&j| staged[j]).collect();
    let mut picked_test = Vec::new();
    for (i, s) in samples.iter().enumerate().filter(|(i, _)| picked[*i]) {
        // A picked sample without a seed is its own task.
        let seed = s.seed.unwrap_or(i as u64);
        if picked_held_out(seed, fraction, split_seed) {
            picked_test.push(i);
        } else {
            train_idx.push(i);
        }
    }
    train_idx.sort_unstable();
    let n_picked_train = train_idx.iter().filter(|&&i| picked[i]).count();
    for k in 0..CLASSES as u32 {
        if !train_idx.iter().any(|&i| y[i] == k) {
            return Err(EstimateError::Train(format!(
                "class {k} has no training samples after holding out the picked test seeds"
            )));
        }
    }
    Ok(Split {
        train_idx,
        test_idx,
        picked_test,
        n_picked_train,
    })
}

/// Confusion, accuracy and recall on the staged test split; the same on the held-out picks.
fn evaluate(scaler: &Scaler, svm: &Ovo, f: &Featurized, sp: &Split) -> Scores {
    let confusion_of = |idx: &[usize]| {
        let mut m = [[0u32; CLASSES]; CLASSES];
        for &i in idx {
            let v: Vote = svm.vote(&scaler.transform(&f.x[i]));
            m[f.y[i] as usize][v.class as usize] += 1;
        }
        let correct: u32 = (0..CLASSES).map(|k| m[k][k]).sum();
        (m, correct as f64 / idx.len().max(1) as f64)
    };
    let (confusion, test_accuracy) = confusion_of(&sp.test_idx);
    let (picked_confusion, picked_accuracy) = if sp.picked_test.is_empty() {
        (None, None)
    } else {
        let (m, a) = confusion_of(&sp.picked_test);
        (Some(m), Some(a))
    };
    let mut recall = [0.0; CLASSES];
    for k in 0..CLASSES {
        let n: u32 = confusion[k].iter().sum();
        if n > 0 {
            recall[k] = confusion[k][k] as f64 / n as f64;
        }
    }
    Scores {
        confusion,
        test_accuracy,
        recall,
        picked_confusion,
        picked_accuracy,
    }
}

/// Standardise on `idx` and fit.
fn fit(
    x: &[Vec<f64>],
    y: &[u32],
    idx: &[usize],
    c: f64,
    gamma: f64,
) -> Result<(Scaler, Ovo), EstimateError> {
    let rows: Vec<&[f64]> = idx.iter().map(|&i| x[i].as_slice()).collect();
    let scaler = Scaler::fit(&rows);
    let xs: Vec<Vec<f64>> = rows.iter().map(|r| scaler.transform(r)).collect();
    let ys: Vec<u32> = idx.iter().map(|&i| y[i]).collect();
    let svm = Ovo::fit(&xs, &ys, c, gamma)?;
    Ok((scaler, svm))
}

/// Per class, shuffle with one seeded stream and put the first round(n·fraction) into training
/// (at least one sample on each side).
pub fn stratified_split(y: &[u32], fraction: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let mut rng = Rng::new(seed);
    let mut train = Vec::new();
    let mut test = Vec::new();
    for k in 0..CLASSES as u32 {
        let mut idx: Vec<usize> = (0..y.len()).filter(|&i| y[i] == k).collect();
        rng.shuffle(&mut idx);
        let n = idx.len();
        // A lone sample trains (a class must be seen to be predicted).
        let n_train = if n <= 1 {
            n
        } else {
            ((n as f64 * fraction).round() as usize).clamp(1, n - 1)
        };
        train.extend_from_slice(&idx[..n_train]);
        test.extend_from_slice(&idx[n_train..]);
    }
    train.sort_unstable();
    test.sort_unstable();
    (train, test)
}

/// Stratified fold number of every index in `idx` (dealt round-robin per class after a shuffle).
fn stratified_folds(y: &[u32], idx: &[usize], k: u32, seed: u64) -> Vec<(usize, u32)> {
    let mut rng = Rng::new(Rng::derive(seed, 1));
    let mut out = Vec::with_capacity(idx.len());
    for class in 0..CLASSES as u32 {
        let mut members: Vec<usize> = idx.iter().copied().filter(|&i| y[i] == class).collect();
        rng.shuffle(&mut members);
        for (j, i) in members.into_iter().enumerate() {
            out.push((i, j as u32 % k));
        }
    }
    out
}

/// Stratified k-fold accuracy over the samples `idx` (scaler refitted inside every fold),
/// counting only the held-out samples for which `scored` is true (all of `idx` still train the
/// folds).
#[allow(clippy::too_many_arguments)]
fn cross_validate(
    x: &[Vec<f64>],
    y: &[u32],
    idx: &[usize],
    k: u32,
    seed: u64,
    c: f64,
    gamma: f64,
    scored: &dyn Fn(usize) -> bool,
) -> Result<f64, EstimateError> {
    let folds = stratified_folds(y, idx, k, seed);
    let mut correct = 0usize;
    let mut total = 0usize;
    for f in 0..k {
        let fit_idx: Vec<usize> = folds.iter().filter(|p| p.1 != f).map(|p| p.0).collect();
        let held: Vec<usize> = folds
            .iter()
            .filter(|p| p.1 == f && scored(p.0))
            .map(|p| p.0)
            .collect();
        if held.is_empty() {
            continue;
        }
        let (scaler, svm) = fit(x, y, &fit_idx, c, gamma)?;
        total += held.len();
        correct += held
            .iter()
            .filter(|&&i| svm.vote(&scaler.transform(&x[i])).class == y[i])
            .count();
    }
    Ok(correct as f64 / total.max(1) as f64)
}

/// Best (C, gamma) by k-fold accuracy on the training split. Small datasets tie often; ties go
/// to the machine with the fewest support vectors on the training split (a sparser machine
/// generalises better — the leave-one-out error is bounded by the support-vector fraction), then
/// to grid order.
fn grid_search(
    x: &[Vec<f64>],
    y: &[u32],
    train_idx: &[usize],
    folds: u32,
    seed: u64,
    score: &dyn Fn(usize) -> bool,
) -> Result<(f64, f64), EstimateError> {
    let mut scored = Vec::new();
    for c in C_GRID {
        for gamma in GAMMA_GRID {
            let acc = cross_validate(x, y, train_idx, folds, seed, c, gamma, score)?;
            tracing::debug!(c, gamma, acc, "grid point");
            scored.push((acc, c, gamma));
        }
    }
    let top = scored.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let mut best: Option<(usize, f64, f64)> = None;
    for &(acc, c, gamma) in &scored {
        if acc < top - 1e-12 {
            continue;
        }
        let n_sv = fit(x, y, train_idx, c, gamma)?.1.n_support();
        if best.is_none_or(|b| n_sv < b.0) {
            best = Some((n_sv, c, gamma));
        }
    }
    let (n_sv, c, gamma) = best.unwrap_or((0, C_GRID[0], GAMMA_GRID[0]));
    tracing::info!(c, gamma, cv = top, n_sv, "grid search");
    Ok((c, gamma))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_is_stratified_seeded_and_disjoint() {
        let y: Vec<u32> = (0..60).map(|i| (i / 20) as u32).collect();
        let (tr, te) = stratified_split(&y, 0.75, 1);
        assert_eq!((tr.len(), te.len()), (45, 15));
        for k in 0..3 {
            assert_eq!(te.iter().filter(|&&i| y[i] == k).count(), 5);
        }
        assert!(tr.iter().all(|i| !te.contains(i)));
        assert_eq!(stratified_split(&y, 0.75, 1), (tr.clone(), te));
        assert_ne!(stratified_split(&y, 0.75, 2).0, tr);
    }

    #[test]
    fn lone_samples_train_and_picked_seeds_split_whole() {
        let (tr, te) = stratified_split(&[0, 1, 1, 2, 2, 2, 2], 0.75, 1);
        assert!(tr.contains(&0) && !te.contains(&0));
        assert_eq!((tr.len(), te.len()), (5, 2));
        let out: Vec<bool> = (0..1000).map(|s| picked_held_out(s, 0.75, 1)).collect();
        let n = out.iter().filter(|&&b| b).count();
        assert!((200..300).contains(&n), "{n} of 1000 seeds held out");
        assert_eq!(picked_held_out(17, 0.75, 1), out[17]);
    }

    #[test]
    fn folds_cover_every_sample_once() {
        let y: Vec<u32> = (0..30).map(|i| (i % 3) as u32).collect();
        let idx: Vec<usize> = (0..30).collect();
        let f = stratified_folds(&y, &idx, 5, 3);
        assert_eq!(f.len(), 30);
        for fold in 0..5 {
            assert_eq!(f.iter().filter(|p| p.1 == fold).count(), 6);
        }
    }
}
