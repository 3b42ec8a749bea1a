use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Dataset folder under recordings/datasets/ (default: the profile's).
    #[arg(long)]
    pub dataset: Option<String>,
    /// Grid-search C and gamma by cross-validation.
    #[arg(long)]
    pub search: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw class-mean spectra with the band marked to this SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write the model here (default: the profile's estimator.model).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("train")
}
