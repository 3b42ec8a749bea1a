//! `ffpick replay DIR`: rerun a simulated campaign from its record and check every task.

use anyhow::{Context, bail};
use ffpick::campaign::CampaignControl;
use ffpick::profile::RigKind;
use ffpick::records;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Campaign record folder.
    pub dir: PathBuf,
    /// Parallel tasks.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let rec = records::open(&args.dir).with_context(|| format!("open {}", args.dir.display()))?;
    if rec.profile.rig().kind != RigKind::Sim {
        bail!(
            "{}: only simulated campaigns can be replayed (rig.kind is not \"sim\")",
            args.dir.display()
        );
    }
    let estimator = super::campaign::load_estimator(&rec.profile)?;
    let factory = super::campaign::rig_factory(&rec.profile)?;
    let control = CampaignControl::new();
    let v = records::replay(
        &rec,
        estimator.as_deref(),
        factory.as_ref(),
        args.jobs.max(1),
        &control,
    )?;
    match v.mismatch {
        None => {
            println!(
                "{}: all {} recorded tasks replayed identically",
                args.dir.display(),
                v.matched
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(m) => {
            eprintln!("{}: {m}", args.dir.display());
            Ok(ExitCode::FAILURE)
        }
    }
}
