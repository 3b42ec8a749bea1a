use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// b-CAP listen address.
    #[arg(long, default_value = "127.0.0.1:5007")]
    pub listen: String,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("sim-cobotta")
}
