use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Refuse a bad profile before the terminal is taken over, so the message stays readable.
    let profile = super::load_profile(&args.profile)?;
    tracing::info!("tui on {}", args.profile.display());
    ffpick::tui::run(
        profile,
        Arc::new(ffpick::tui::library_services::RealServices::default()),
    )?;
    Ok(ExitCode::SUCCESS)
}
