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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.what {
        What::Movestop {
            profile,
            count,
            pose,
            csv,
        } => movestop(&profile, count, pose, &csv),
        // Wired to the pipeline by the lead (issue 5).
        What::Pick { .. } => super::not_built("sim pick"),
    }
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
    let mut rig = ffpick::sim::SimRig::new(&profile)?;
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
