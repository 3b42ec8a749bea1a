//! Gain tuning on simulated campaigns (paper §V: per-object gains would help M3).
//!
//! A coarse-to-fine coordinate search: from the profile's values, each knob in turn is scaled up
//! and down by the round's factor (×2, ×1.5, ×1.2, ×1.1), and a change is kept when the score of
//! a fixed set of simulated tasks improves. The tasks are the same for every candidate (campaign
//! seed and pile seeds fixed), so the search is deterministic: the same profile, options and
//! evaluation count give the same result. A wall-clock budget only cuts the search short; the
//! result names how many evaluations it ran, so `max_evals` reproduces it exactly.

use crate::campaign::{self, CampaignControl, Options as RunOptions, Summary, TaskRecord};
use crate::profile::{Profile, ProfileError, RawProfile};
use std::time::Instant;

/// One tunable profile value with its search range.
pub struct Knob {
    pub key: &'static str,
    get: fn(&RawProfile) -> f64,
    set: fn(&mut RawProfile, f64),
    pub lo: f64,
    pub hi: f64,
}

impl Knob {
    pub fn get(&self, p: &Profile) -> f64 {
        (self.get)(p.raw())
    }
}

macro_rules! knob {
    ($key:literal, $($path:ident).+, $lo:expr, $hi:expr) => {
        Knob {
            key: $key,
            get: |r| r.$($path).+,
            set: |r, v| r.$($path).+ = v,
            lo: $lo,
            hi: $hi,
        }
    };
}

/// What the search may change: the control gains, d_ref, the seating tolerances and the grasp
/// threshold and ride margin. Ranges stay inside what validation accepts.
pub const KNOBS: &[Knob] = &[
    knob!("control.kx", control.kx, 0.001, 0.2),
    knob!("control.ky", control.ky, 0.001, 0.2),
    knob!("control.kyd", control.kyd, 0.0, 1.0),
    knob!("control.kz", control.kz, 0.02, 1.0),
    knob!("control.krx", control.krx, 0.05, 5.0),
    knob!("control.krz", control.krz, 0.005, 0.5),
    knob!("control.d_ref_mm", control.d_ref_mm, 0.7, 2.4),
    knob!(
        "control.converge_tol_mm",
        control.converge_tol_mm,
        0.02,
        0.5
    ),
    knob!(
        "control.converge_tol_rx_mm",
        control.converge_tol_rx_mm,
        0.02,
        1.0
    ),
    knob!(
        "control.converge_tol_dy_deg",
        control.converge_tol_dy_deg,
        0.2,
        4.0
    ),
    knob!("control.load_margin_mm", control.load_margin_mm, 0.01, 0.5),
    knob!("grasp.l2_threshold", grasp.l2_threshold, 0.6, 4.0),
    knob!("grasp.ride_margin_mm", grasp.ride_margin_mm, 0.05, 2.0),
    // Too weak and Eq. 6 misses the grip, too strong and bolts are squeezed out from the tip edges.
    knob!("grasp.close_force_n", grasp.close_force_n, 0.2, 1.0),
];

/// Scale factors of the rounds, coarse to fine.
pub const ROUND_FACTORS: [f64; 4] = [2.0, 1.5, 1.2, 1.1];

/// Score points one second of mean task time costs (1 % of success is one point).
pub const SECONDS_WEIGHT: f64 = 0.5;

#[derive(Debug, Clone)]
pub struct Options {
    /// Tasks per evaluation, split over the piles.
    pub trials: u32,
    pub jobs: usize,
    /// Campaign seed of the evaluation tasks (keep it apart from the seeds results are reported on).
    pub seed: u64,
    /// Number of pile seeds (the profile's `rig.sim.seed`, then seeds derived from it).
    pub piles: u32,
    /// Stop after this many evaluations (the first one is the profile itself).
    pub max_evals: u32,
    /// Stop starting evaluations after this much wall time, s.
    pub budget_s: f64,
}

/// The figures of one evaluated profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub summary: Summary,
    pub score: f64,
}

/// One step of the search, for progress display.
#[derive(Debug, Clone)]
pub struct Step {
    pub index: u32,
    /// `None` for the starting profile.
    pub change: Option<(&'static str, f64)>,
    pub eval: Evaluation,
    pub kept: bool,
    pub best_score: f64,
}

#[derive(Debug)]
pub struct Tuned {
    pub profile: Profile,
    pub start: Evaluation,
    pub best: Evaluation,
    pub evals: u32,
    /// Each kept change, in order.
    pub changes: Vec<(&'static str, f64)>,
}

#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    #[error("tuning runs on the simulated rig; {0} is not a [rig.sim] profile")]
    NotSim(String),
    #[error("{0}")]
    Profile(#[from] ProfileError),
    #[error("campaign: {0}")]
    Campaign(#[from] campaign::CampaignError),
}

/// success % − [`SECONDS_WEIGHT`] · mean task time.
pub fn score(s: &Summary) -> f64 {
    s.success_rate.unwrap_or(0.0) * 100.0 - SECONDS_WEIGHT * s.mean_task_time_s
}

/// Run the evaluation tasks of `opts` on `profile` (5-DoF only) and summarise them.
pub fn evaluate(profile: &Profile, opts: &Options) -> Result<Evaluation, TuneError> {
    let sim = profile
        .rig()
        .sim
        .clone()
        .ok_or_else(|| TuneError::NotSim(profile.source.display().to_string()))?;
    let piles = opts.piles.max(1);
    let per_pile = opts.trials.div_ceil(piles).max(1);
    let mut records: Vec<TaskRecord> = Vec::new();
    for i in 0..piles {
        let pile_seed = if i == 0 {
            sim.seed
        } else {
            crate::rng::Rng::derive(sim.seed, 0x7113_0000 + i as u64)
        };
        let p = profile.edited(|r| {
            r.campaign.estimation = false;
            r.campaign.trials = per_pile;
            r.campaign.seed = opts.seed;
            if let Some(s) = r.rig.sim.as_mut() {
                s.seed = pile_seed;
            }
        })?;
        let factory = crate::rigs::factory(&p);
        let control = CampaignControl::new();
        let mut sink: Vec<TaskRecord> = Vec::new();
        campaign::run(
            &p,
            None,
            factory.as_ref(),
            RunOptions {
                jobs: opts.jobs.max(1),
                ..RunOptions::default()
            },
            &control,
            &mut sink,
            &|_, _| {},
        )?;
        records.extend(sink);
    }
    let summary = campaign::summarize(records.iter().map(|r| &r.outcome));
    let score = score(&summary);
    Ok(Evaluation { summary, score })
}

/// The coordinate search. `on_step` sees every evaluation as it finishes.
pub fn tune(
    profile: &Profile,
    opts: &Options,
    on_step: &mut dyn FnMut(&Step),
) -> Result<Tuned, TuneError> {
    let t0 = Instant::now();
    let start = evaluate(profile, opts)?;
    let mut index = 1;
    on_step(&Step {
        index,
        change: None,
        eval: start.clone(),
        kept: true,
        best_score: start.score,
    });
    let mut best_profile = profile.clone();
    let mut best = start.clone();
    let mut changes = Vec::new();
    let out_of_budget =
        |index: u32| index >= opts.max_evals || t0.elapsed().as_secs_f64() >= opts.budget_s;
    'search: for factor in ROUND_FACTORS {
        for knob in KNOBS {
            let here = knob.get(&best_profile);
            let mut candidates = vec![];
            for v in [here * factor, here / factor] {
                let v = round_sig(v.clamp(knob.lo, knob.hi));
                if (v - here).abs() > 1e-12 && !candidates.contains(&v) {
                    candidates.push(v);
                }
            }
            let mut improved: Option<(f64, Profile, Evaluation)> = None;
            for v in candidates {
                if out_of_budget(index) {
                    break 'search;
                }
                let Ok(p) = best_profile.edited(|r| (knob.set)(r, v)) else {
                    continue;
                };
                let eval = evaluate(&p, opts)?;
                index += 1;
                let bar = improved.as_ref().map_or(best.score, |(_, _, e)| e.score);
                let kept = eval.score > bar;
                on_step(&Step {
                    index,
                    change: Some((knob.key, v)),
                    eval: eval.clone(),
                    kept,
                    best_score: bar.max(eval.score),
                });
                if kept {
                    improved = Some((v, p, eval));
                }
            }
            if let Some((v, p, e)) = improved {
                best_profile = p;
                best = e;
                changes.push((knob.key, v));
            }
        }
    }
    Ok(Tuned {
        profile: best_profile,
        start,
        best,
        evals: index,
        changes,
    })
}

/// Three significant digits, so tuned profiles read like hand-written ones.
fn round_sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let mag = 10f64.powi(v.abs().log10().floor() as i32 - 2);
    (v / mag).round() * mag
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_trade_one_percent_for_two_seconds() {
        let s = Summary {
            success_rate: Some(0.9),
            mean_task_time_s: 12.0,
            ..Summary::default()
        };
        assert!((score(&s) - (90.0 - 6.0)).abs() < 1e-9);
    }

    #[test]
    fn rounding_keeps_three_digits() {
        assert_eq!(round_sig(0.123456), 0.123);
        assert_eq!(round_sig(1234.5), 1230.0);
        assert_eq!(round_sig(0.0), 0.0);
    }

    #[test]
    fn every_knob_reads_and_writes_its_key() {
        let p = Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml"))
            .expect("shipped profile");
        for k in KNOBS {
            let v = k.get(&p);
            assert!(
                (k.lo..=k.hi).contains(&v),
                "{} = {v} is outside its range",
                k.key
            );
            let edited = p
                .edited(|r| (k.set)(r, k.lo))
                .expect("lower bound is valid");
            assert_eq!(k.get(&edited), k.lo, "{}", k.key);
            let text = edited.to_toml();
            let (table, name) = k.key.split_once('.').expect("table.key");
            let value: toml::Value = toml::from_str(&text).expect("resolved toml");
            assert_eq!(value[table][name].as_float(), Some(k.lo), "{}", k.key);
        }
    }
}
