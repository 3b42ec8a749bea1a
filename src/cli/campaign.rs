use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Number of tasks (default: the profile's campaign.trials).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Campaign seed (default: the profile's campaign.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// 5-DoF control only (paper Table II's first condition).
    #[arg(long)]
    pub no_estimation: bool,
    /// Parallel tasks (simulated rig).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Record folder (default: recordings/campaigns/<generated name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Carry on an interrupted campaign from its record folder.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("campaign")
}
