use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// One staged move-and-stop: `count` bolts placed in `pose`, then the excitation.
    Movestop {
        /// Profile file (TOML).
        #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
        profile: PathBuf,
        /// Bolts held: 0, 1 or 2.
        #[arg(long, default_value_t = 1)]
        count: u32,
        /// Grasp pose 1–4 (paper Fig. 8).
        #[arg(long, default_value_t = 1)]
        pose: u8,
        /// Output CSV (time and the six channels).
        #[arg(long)]
        csv: PathBuf,
    },
    /// One blind pick from the simulated bin.
    Pick {
        /// Profile file (TOML).
        #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
        profile: PathBuf,
        /// Task seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output CSV (time and the six channels).
        #[arg(long)]
        csv: PathBuf,
    },
    /// The ringing the estimator listens to: dominant t2 frequency, 2–20 Hz energy and peak of a
    /// staged move-and-stop per sheet, pose and bolt count (a markdown table).
    Ringing {
        /// Profiles to tabulate.
        #[arg(long, default_values = ["profiles/m6-sim.toml", "profiles/m3-sim.toml"])]
        profile: Vec<PathBuf>,
        /// Bolts in the (unused) pile; a few keep the table quick.
        #[arg(long, default_value_t = 4)]
        bolts: u32,
    },
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.what {
        What::Movestop {
            profile,
            count,
            pose,
            csv,
        } => movestop(&profile, count, pose, &csv),
        What::Pick { profile, seed, csv } => pick(&profile, seed, &csv),
        What::Ringing { profile, bolts } => super::sim_ringing::run(&profile, bolts),
    }
}

/// Forwards every call to the rig and keeps every sample it hands out.
struct Recording<'a> {
    rig: &'a mut dyn ffpick::rig::Rig,
    trace: ffpick::trace::Trace,
}

impl ffpick::rig::SensorStream for Recording<'_> {
    fn next_sample(&mut self) -> Result<ffpick::sensor::Sample, ffpick::rig::RigError> {
        let s = self.rig.next_sample()?;
        self.trace.push(&s);
        Ok(s)
    }
    ffpick::forward_rig!(self.rig => link_health);
}
impl ffpick::rig::Arm for Recording<'_> {
    ffpick::forward_rig!(self.rig => Arm);
}
impl ffpick::rig::Gripper for Recording<'_> {
    ffpick::forward_rig!(self.rig => Gripper);
}
impl ffpick::rig::Rig for Recording<'_> {
    ffpick::forward_rig!(self.rig => Rig);
}

/// One blind pick task (with the profile's retries) on the simulated rig, every sample to CSV.
fn pick(profile: &std::path::Path, seed: u64, csv: &std::path::Path) -> anyhow::Result<ExitCode> {
    use anyhow::Context;
    use ffpick::rig::Rig as _;
    let profile = super::load_profile(profile)?;
    // A cobotta profile's [rig.sim] world is the one its virtual COBOTTA serves.
    let profile = profile.edited(|r| r.rig.kind = ffpick::profile::RigKind::Sim)?;
    let mut rig = ffpick::rigs::open(&profile)?;
    let estimator = super::campaign::load_estimator(&profile)?;
    let mut rec = Recording {
        rig: rig.as_mut(),
        trace: ffpick::trace::Trace::new(profile.period_s()),
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let outcome = ffpick::pipeline::run_task(
        &mut rec,
        &profile,
        estimator.as_deref(),
        seed,
        &stop,
        &mut |_| {},
    )?;
    std::fs::write(csv, rec.trace.to_csv())
        .with_context(|| format!("writing {}", csv.display()))?;
    eprintln!(
        "{}: task seed {seed}: {:?} after {} attempt(s), {:.1} s of rig time, {} samples -> {}; bolts placed (truth): {}",
        rec.describe(),
        outcome.end,
        outcome.attempts.len(),
        outcome.time_s,
        rec.trace.len(),
        csv.display(),
        outcome
            .placed_true
            .map_or("-".to_string(), |n| n.to_string()),
    );
    Ok(ExitCode::SUCCESS)
}

fn movestop(
    profile: &std::path::Path,
    count: u32,
    pose: u8,
    csv: &std::path::Path,
) -> anyhow::Result<ExitCode> {
    use anyhow::Context;
    use ffpick::rig::{Arm, GraspPose, Rig};
    let profile = super::load_profile(profile)?;
    let grasp = GraspPose::from_number(pose)
        .with_context(|| format!("--pose {pose}: the grasp poses are 1 to 4"))?;
    anyhow::ensure!(
        count <= 2,
        "--count {count}: staged grasps hold 0, 1 or 2 bolts"
    );
    let mut rig = ffpick::rigs::open_sim(&profile)?;
    rig.begin_task(profile.rig().sim.as_ref().map_or(1, |s| s.seed))?;
    rig.stage_grasp(count, grasp)?;
    let start = rig.pose();
    let (trace, _) = ffpick::movestop::move_and_stop(
        &mut rig,
        profile.move_stop(),
        start,
        profile.period_s(),
        &mut |_| {},
    )?;
    std::fs::write(csv, trace.to_csv()).with_context(|| format!("writing {}", csv.display()))?;
    let truth = rig.ground_truth().unwrap_or_default();
    eprintln!(
        "{}: staged {count} in pose {pose} ({}), {} samples -> {}; held after the stop: {}",
        rig.describe(),
        grasp.describe(),
        trace.len(),
        csv.display(),
        truth.held
    );
    Ok(ExitCode::SUCCESS)
}
