//! `ffpick bench`: speed measured on the machine it runs on — medians of repeated runs, as a
//! table for people or JSON for machines. Nothing here is asserted in tests; the numbers go into
//! the README with the command that produced them.

use serde::Serialize;
use std::time::Instant;

/// Why a measurement could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    OpenRig(#[from] crate::rigs::OpenRigError),
    #[error(transparent)]
    Pipeline(#[from] crate::pipeline::PipelineError),
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    #[error(transparent)]
    Profile(#[from] crate::profile::ProfileError),
    #[error(transparent)]
    Campaign(#[from] crate::campaign::CampaignError),
}

/// One measured figure.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    pub name: String,
    pub value: f64,
    pub unit: String,
    /// The speed goal the figure is measured against, as text ("< 2000 ns"), if it has one.
    pub target: Option<String>,
    /// Whether the goal is met (None without a goal).
    pub met: Option<bool>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Report {
    pub machine: String,
    pub quick: bool,
    pub entries: Vec<Entry>,
}

impl Report {
    pub fn push(&mut self, name: &str, value: f64, unit: &str) {
        self.entries.push(Entry {
            name: name.into(),
            value,
            unit: unit.into(),
            target: None,
            met: None,
        });
    }

    /// Record a figure against an upper (`below = true`) or lower bound.
    pub fn push_goal(&mut self, name: &str, value: f64, unit: &str, bound: f64, below: bool) {
        let (sym, met) = if below {
            ("<", value < bound)
        } else {
            (">=", value >= bound)
        };
        self.entries.push(Entry {
            name: name.into(),
            value,
            unit: unit.into(),
            target: Some(format!("{sym} {bound} {unit}")),
            met: Some(met),
        });
    }

    pub fn table(&self) -> String {
        let mut out = format!(
            "ffpick bench on {}{}\n",
            self.machine,
            if self.quick { " (quick)" } else { "" }
        );
        out.push_str(&format!(
            "{:<48} {:>14} {:<10} {}\n",
            "measure", "value", "unit", "goal"
        ));
        for e in &self.entries {
            let goal = match (&e.target, e.met) {
                (Some(t), Some(true)) => format!("{t}  met"),
                (Some(t), Some(false)) => format!("{t}  MISSED"),
                _ => String::new(),
            };
            out.push_str(&format!(
                "{:<48} {:>14} {:<10} {}\n",
                e.name,
                fmt_value(e.value),
                e.unit,
                goal
            ));
        }
        out
    }
}

fn fmt_value(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

pub fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(|a, b| a.total_cmp(b));
    let n = xs.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// Peak resident memory of this process (VmHWM), MiB; None where /proc is missing.
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// "x86_64 linux, 2 cpus" — what the numbers were measured on.
pub fn machine() -> String {
    let cpus = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!(
        "{} {}, {cpus} cpus",
        std::env::consts::ARCH,
        std::env::consts::OS
    )
}

/// Nanoseconds per control step: Eqs. 1–5 with limits, convergence tracking and Eq. 6 on a
/// stream of varied samples (varied so the optimiser cannot hoist the work out of the loop).
pub fn control_step_ns(profile: &crate::profile::Profile, steps: usize) -> f64 {
    use crate::sensor::{FingerReading, Sample};
    let k = profile.control();
    let period = profile.period_s();
    let threshold = profile.grasp().l2_threshold;
    let samples: Vec<Sample> = (0..256)
        .map(|i| {
            let x = i as f64 * 0.013;
            let f = |p: f64| FingerReading {
                t1: (x + p).sin() * 3.0,
                t2: (x * 1.7 + p).cos() * 3.0,
                d: 0.3 + (x + p).sin().abs(),
            };
            Sample {
                seq: i,
                t: i as f64 * period,
                fingers: [f(0.0), f(1.0)],
                saturated: 0,
            }
        })
        .collect();
    let mut pose = crate::pose::Pose::at(250.0, 0.0, 40.0);
    let mut conv = crate::control::Convergence::default();
    let mut grasped = 0u32;
    let t = Instant::now();
    for i in 0..steps {
        let s = &samples[i % samples.len()];
        let c = crate::control::feedback(s, k, period);
        pose = c.apply(&pose);
        conv.update(s, k, 0.3);
        grasped += crate::grasp::exceeds(s, threshold) as u32;
    }
    let elapsed = t.elapsed().as_secs_f64();
    std::hint::black_box((pose, grasped));
    elapsed * 1e9 / steps as f64
}

/// Median µs of feature extraction + one-vs-one prediction over seeded synthetic traces of the
/// profile's shape (so the figure does not depend on the simulation).
pub fn estimation_us(
    model: &crate::estimate::Model,
    profile: &crate::profile::Profile,
    calls: usize,
) -> f64 {
    let traces: Vec<_> = (0..32)
        .map(|i| crate::estimate::synthetic::trace(profile, (i % 3) as u32, None, i))
        .collect();
    let mut times = Vec::with_capacity(calls);
    for i in 0..calls.max(1) {
        let t = &traces[i % traces.len()];
        let start = Instant::now();
        let _ = std::hint::black_box(model.predict(std::hint::black_box(t)));
        times.push(start.elapsed().as_secs_f64() * 1e6);
    }
    median(&mut times)
}

/// Full pipeline tasks on the simulated rig (pile settled beforehand, as in a campaign).
#[derive(Debug, Clone, Copy)]
pub struct TaskSpeed {
    /// Simulated seconds per wall second, median over the tasks.
    pub rtf_wall: f64,
    /// Simulated seconds per CPU second of the (single) thread — the cost on one idle core.
    pub rtf_cpu: f64,
    /// Mean simulated task time, s.
    pub mean_task_s: f64,
}

pub fn task_speed(
    profile: &crate::profile::Profile,
    estimator: Option<&dyn crate::counting::CountEstimator>,
    tasks: u64,
) -> Result<TaskSpeed, BenchError> {
    let mut rig = crate::rigs::open(profile)?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (mut wall_rtf, mut cpu_rtf) = (Vec::new(), Vec::new());
    let mut sim_total = 0.0;
    for i in 0..tasks.max(1) {
        let seed = crate::campaign::task_seed(profile.campaign().seed, i);
        let t = Instant::now();
        let c0 = crate::sim::speed::thread_cpu_s();
        let out =
            crate::pipeline::run_task(rig.as_mut(), profile, estimator, seed, &stop, &mut |_| {})?;
        let wall = t.elapsed().as_secs_f64();
        let cpu = crate::sim::speed::cpu_since(c0);
        sim_total += out.time_s;
        wall_rtf.push(out.time_s / wall.max(1e-9));
        cpu_rtf.push(if cpu > 0.0 {
            out.time_s / cpu
        } else {
            f64::NAN
        });
    }
    Ok(TaskSpeed {
        rtf_wall: median(&mut wall_rtf),
        rtf_cpu: median(&mut cpu_rtf),
        mean_task_s: sim_total / tasks.max(1) as f64,
    })
}

/// Wall seconds to settle the profile's pile from scratch (no cache), and the simulated seconds.
pub fn settle_secs(profile: &crate::profile::Profile) -> Result<(f64, f64), BenchError> {
    let s = crate::sim::speed::time_settle(profile)?;
    Ok((s.wall_s, s.sim_s))
}

/// Campaign throughput in tasks per wall minute with `jobs` workers.
pub fn campaign_tasks_per_min(
    profile: &crate::profile::Profile,
    estimator: Option<&dyn crate::counting::CountEstimator>,
    tasks: u32,
    jobs: usize,
) -> Result<f64, BenchError> {
    let p = profile.edited(|r| r.campaign.trials = tasks)?;
    let factory = crate::rigs::factory(&p);
    // Settle (and cache) the pile first so the figure is steady-state throughput.
    crate::rigs::open(&p)?;
    let control = crate::campaign::CampaignControl::new();
    let mut sink: Vec<crate::campaign::TaskRecord> = Vec::new();
    let t = Instant::now();
    crate::campaign::run(
        &p,
        estimator,
        factory.as_ref(),
        crate::campaign::Options {
            jobs,
            ..Default::default()
        },
        &control,
        &mut sink,
        &|_, _| {},
    )?;
    Ok(sink.len() as f64 / (t.elapsed().as_secs_f64() / 60.0))
}

/// The profile with `bolts` bolts, the bin floor scaled to keep the pile about as deep as the
/// shipped one (60 bolts).
pub fn with_bolts(
    profile: &crate::profile::Profile,
    bolts: u32,
) -> Result<crate::profile::Profile, crate::profile::ProfileError> {
    let base = profile
        .rig()
        .sim
        .as_ref()
        .map(|s| s.bolts)
        .unwrap_or(60)
        .max(1);
    let scale = (bolts as f64 / base as f64).sqrt().max(1.0);
    profile.edited(|r| {
        if let Some(s) = r.rig.sim.as_mut() {
            s.bolts = bolts;
        }
        r.rig.bin.size_mm[0] *= scale;
        r.rig.bin.size_mm[1] *= scale;
    })
}
