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

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("sim")
}
