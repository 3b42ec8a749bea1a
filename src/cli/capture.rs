use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Bolts per sample: 0, 1 or 2. Without it, the next step of the paper's plan.
    #[arg(long)]
    pub count: Option<u32>,
    /// Grasp pose 1–4 (paper Fig. 8) for one-bolt samples; without it, cycled.
    #[arg(long)]
    pub pose: Option<u8>,
    /// Samples to take.
    #[arg(long, default_value_t = 1)]
    pub samples: u32,
    /// Dataset folder under recordings/datasets/ (default: the profile's).
    #[arg(long)]
    pub dataset: Option<String>,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("capture")
}
