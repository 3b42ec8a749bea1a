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
    // Without this the terminal layer says only "No such device or address (os error 6)".
    use std::io::IsTerminal;
    anyhow::ensure!(
        std::io::stdin().is_terminal() && std::io::stdout().is_terminal(),
        "the TUI needs a terminal (its input and output are not one here); in scripts use the \
         subcommands (`ffpick --help`: capture, train, campaign, report …)"
    );
    tracing::info!("tui on {}", args.profile.display());
    ffpick::tui::run(
        profile,
        Arc::new(ffpick::tui::library_services::RealServices::default()),
    )?;
    Ok(ExitCode::SUCCESS)
}
