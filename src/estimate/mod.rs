//! Count estimation (paper §III-E): FFT band features of the move-and-stop trace, standardised,
//! classified by a one-vs-one RBF SVM into 0, 1 or 2 (= two or more) held bolts; model files
//! that refuse to run on a profile that would feed them different features.
//!
//! - [`features`]: spectrum and band features (rustfft).
//! - [`scaler`]: standardisation fitted on the training set.
//! - [`ovo`]: one-vs-one voting on linfa-svm binary machines.
//! - [`train()`]: seeded stratified split, k-fold CV, grid search, Fisher-score band suggestion.
//! - [`plot`]: class-mean spectra as SVG (paper Figs. 12–13).
//! - model files: JSON written atomically, refused on load when inconsistent (`model_file`).
//! - [`synthetic`]: seeded damped-sinusoid traces for tests and benchmarks.

pub mod features;
pub mod fisher;
mod model_file;
pub mod model_history;
pub mod ovo;
pub mod plausible;
pub mod plot;
pub mod ringing;
pub mod scaler;
pub mod synthetic;
pub mod train;

pub use features::{FeatureExtractor, FeatureSpec};
pub use model_file::{MAX_SAMPLE_RATE_HZ, MAX_WINDOW_LEN};
pub use ovo::{CLASSES, Ovo, PairSvm, Vote};
pub use scaler::Scaler;
pub use train::{TrainReport, train};

use crate::counting::{CountError, CountEstimate, CountEstimator};
use crate::profile::{Axis, Profile};
use crate::rig::GraspPose;
use crate::trace::Trace;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::OnceLock;

/// Identifies a model file; bumped when the meaning of a field changes.
pub const MODEL_FORMAT: &str = "ffpick-count-model";
pub const MODEL_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
    #[error("{path}: not a usable model file: {reason}")]
    Format { path: String, reason: String },
    /// The model was made for other features than the profile produces.
    #[error("{0}")]
    Incompatible(String),
    #[error("features: {0}")]
    Spec(String),
    #[error("trace: {0}")]
    Trace(String),
    #[error("training: {0}")]
    Train(String),
}

/// How a sample's grasp came about. Staged and hand-placed grasps sit where the capture put
/// them; picked ones are wherever a blind pick left the bolt, which is what the pipeline meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// Staged by the simulation (samples from before origins were recorded read as this).
    #[default]
    Staged,
    /// Placed between the fingers by a technician.
    Placed,
    /// Held after a blind pick with the profile's pipeline.
    Picked,
}

impl Origin {
    pub fn name(self) -> &'static str {
        match self {
            Origin::Staged => "staged",
            Origin::Placed => "placed",
            Origin::Picked => "picked",
        }
    }
}

/// One labelled move-and-stop recording.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledTrace {
    pub trace: Trace,
    /// Bolts held: 0, 1 or 2 (2 = two or more).
    pub count: u32,
    /// Grasp pose of a one-bolt sample (paper Fig. 8), if known.
    pub pose: Option<GraspPose>,
    pub origin: Origin,
    /// Task seed of the pick or staging (picked samples are split into train/test by it).
    pub seed: Option<u64>,
    /// Sample file name, for messages.
    pub file: String,
}

/// The move-and-stop excitation the model was trained with (the quiet lead-in is not part of
/// the trace, so it is not compared).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Excitation {
    pub speed_mm_s: f64,
    pub distance_mm: f64,
    pub accel_mm_s2: f64,
    pub axis: Axis,
}

impl Excitation {
    pub fn from_profile(profile: &Profile) -> Excitation {
        let m = profile.move_stop();
        Excitation {
            speed_mm_s: m.speed_mm_s,
            distance_mm: m.distance_mm,
            accel_mm_s2: m.accel_mm_s2,
            axis: m.axis,
        }
    }
}

/// A trained count estimator: everything needed to turn a trace into a count, in one file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    pub format: String,
    pub version: u32,
    /// Object name from the profile ("M6").
    pub object: String,
    pub features: FeatureSpec,
    pub excitation: Excitation,
    /// `Profile::section_hash("estimator")` of the training profile.
    pub estimator_hash: String,
    pub scaler: Scaler,
    pub svm: Ovo,
    /// Training samples per class.
    pub trained_per_class: [u32; CLASSES],
    #[serde(skip)]
    extractor: OnceLock<FeatureExtractor>,
    /// Where it was loaded from, for messages.
    #[serde(skip)]
    source: Option<PathBuf>,
}

impl PartialEq for Model {
    fn eq(&self, o: &Model) -> bool {
        self.format == o.format
            && self.version == o.version
            && self.object == o.object
            && self.features == o.features
            && self.excitation == o.excitation
            && self.estimator_hash == o.estimator_hash
            && self.scaler == o.scaler
            && self.svm == o.svm
            && self.trained_per_class == o.trained_per_class
    }
}

/// A prediction with the pairwise decision values behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct Explained {
    pub vote: Vote,
    /// (classes, decision value) per pairwise machine; ≥ 0 means the first class won.
    pub decisions: Vec<([u32; 2], f64)>,
    /// The largest |f + ρ| of the machines: what the support vectors contribute. Near 0 when
    /// the features are far from all of them, where every decision falls back to −ρ.
    pub evidence: f64,
}

impl Model {
    pub(crate) fn new(
        profile: &Profile,
        features: FeatureSpec,
        scaler: Scaler,
        svm: Ovo,
        trained_per_class: [u32; CLASSES],
    ) -> Model {
        Model {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            object: profile.object().name.clone(),
            features,
            excitation: Excitation::from_profile(profile),
            estimator_hash: profile.section_hash("estimator"),
            scaler,
            svm,
            trained_per_class,
            extractor: OnceLock::new(),
            source: None,
        }
    }

    fn name(&self) -> String {
        match &self.source {
            Some(p) => format!("model {}", p.display()),
            None => "the model".into(),
        }
    }

    fn extractor(&self) -> Result<&FeatureExtractor, EstimateError> {
        if let Some(ex) = self.extractor.get() {
            return Ok(ex);
        }
        let ex = FeatureExtractor::new(&self.features)?;
        Ok(self.extractor.get_or_init(|| ex))
    }

    /// Refuse a profile whose features, rate or excitation differ from the training ones: such a
    /// model would run and silently mispredict.
    pub fn check_compatible(&self, profile: &Profile) -> Result<(), EstimateError> {
        let want = FeatureSpec::from_profile(profile)?;
        let have = &self.features;
        let retrain = format!(
            "retrain with `ffpick train --profile {}`",
            profile.source.display()
        );
        let mismatch = |what: &str, model: String, prof: String| {
            EstimateError::Incompatible(format!(
                "{} was trained for {what} {model}, but profile {} uses {prof}; {retrain}",
                self.name(),
                profile.source.display()
            ))
        };
        if have
            .band_hz
            .iter()
            .zip(&want.band_hz)
            .any(|(a, b)| (a - b).abs() > 1e-9)
        {
            return Err(mismatch(
                "the band",
                fmt_band(have.band_hz),
                fmt_band(want.band_hz),
            ));
        }
        if have.channels != want.channels {
            return Err(mismatch(
                "the channels",
                have.channels.join(","),
                want.channels.join(","),
            ));
        }
        if (have.sample_rate_hz - want.sample_rate_hz).abs() > 1e-9 {
            return Err(mismatch(
                "a sample rate of",
                format!("{} Hz", have.sample_rate_hz),
                format!("{} Hz", want.sample_rate_hz),
            ));
        }
        if have.window_len != want.window_len {
            return Err(mismatch(
                "a window of",
                format!("{} samples", have.window_len),
                format!("{} samples", want.window_len),
            ));
        }
        if have.window != want.window {
            return Err(mismatch(
                "the window",
                format!("{:?}", have.window).to_lowercase(),
                format!("{:?}", want.window).to_lowercase(),
            ));
        }
        let exc = Excitation::from_profile(profile);
        if self.excitation != exc {
            return Err(mismatch(
                "the move-and-stop",
                fmt_excitation(&self.excitation),
                fmt_excitation(&exc),
            ));
        }
        if self.object != profile.object().name {
            return Err(mismatch(
                "object",
                self.object.clone(),
                profile.object().name.clone(),
            ));
        }
        if self.estimator_hash != profile.section_hash("estimator") {
            // C, gamma, split or file names may differ after a search; features do not.
            tracing::debug!(
                "{}: estimator section hash differs from the profile's (features match)",
                self.name()
            );
        }
        Ok(())
    }

    /// Standardised feature vector of a trace; a non-finite feature (a NaN or infinite sample)
    /// is refused, it would vote for an arbitrary class.
    pub fn features_of(&self, trace: &Trace) -> Result<Vec<f64>, EstimateError> {
        let raw = self.extractor()?.extract(trace)?;
        let x = self.scaler.transform(&raw);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(EstimateError::Trace(
                "a feature is not finite (NaN or infinite samples in the window)".into(),
            ));
        }
        Ok(x)
    }

    /// The pairwise decision values; any non-finite one is refused.
    fn decisions(&self, x: &[f64]) -> Result<Vec<([u32; 2], f64)>, EstimateError> {
        let d: Vec<_> = self
            .svm
            .pairs
            .iter()
            .map(|p| (p.classes, p.decision(x, self.svm.gamma)))
            .collect();
        if let Some((k, v)) = d.iter().find(|(_, v)| !v.is_finite()) {
            return Err(EstimateError::Trace(format!(
                "decision value of machine {k:?} is {v}: no count can be given"
            )));
        }
        Ok(d)
    }

    /// Feature extraction plus one-vs-one voting — the whole per-trace cost (benchmarked).
    pub fn predict(&self, trace: &Trace) -> Result<CountEstimate, EstimateError> {
        let x = self.features_of(trace)?;
        self.decisions(&x)?;
        let v = self.svm.vote(&x);
        Ok(CountEstimate {
            count: v.class,
            votes: v.votes,
        })
    }

    /// The prediction with each pairwise decision value (for `ffpick estimate`).
    pub fn explain(&self, trace: &Trace) -> Result<Explained, EstimateError> {
        let x = self.features_of(trace)?;
        let decisions = self.decisions(&x)?;
        let evidence = self
            .svm
            .pairs
            .iter()
            .zip(&decisions)
            .map(|(p, (_, f))| (f + p.rho).abs())
            .fold(0.0, f64::max);
        Ok(Explained {
            decisions,
            vote: self.svm.vote(&x),
            evidence,
        })
    }

    /// FNV-1a of the model's JSON content.
    pub fn content_hash(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        crate::hashing::fnv1a_hex(text.as_bytes())
    }
}

impl From<EstimateError> for CountError {
    fn from(e: EstimateError) -> CountError {
        match e {
            EstimateError::Trace(_) => CountError::Trace(e.to_string()),
            _ => CountError::Estimator(e.to_string()),
        }
    }
}

impl CountEstimator for Model {
    fn estimate(&self, trace: &Trace) -> Result<CountEstimate, CountError> {
        Ok(self.predict(trace)?)
    }

    fn model_hash(&self) -> String {
        self.content_hash()
    }

    fn decide(&self, trace: &Trace) -> Result<crate::counting::Decided, CountError> {
        let e = self.explain(trace)?;
        Ok(crate::counting::Decided {
            estimate: CountEstimate {
                count: e.vote.class,
                votes: e.vote.votes,
            },
            decisions: Some(e.decisions),
            evidence: Some(e.evidence),
        })
    }
}

fn fmt_band(b: [f64; 2]) -> String {
    format!("{}–{} Hz", b[0], b[1])
}

fn fmt_excitation(e: &Excitation) -> String {
    let axis = match e.axis {
        Axis::X => "x",
        Axis::Y => "y",
    };
    format!(
        "{} mm along {axis} at {} mm/s ({} mm/s²)",
        e.distance_mm, e.speed_mm_s, e.accel_mm_s2
    )
}
