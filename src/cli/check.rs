use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    pub profile: PathBuf,
    /// Only validate; print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    if !args.quiet {
        println!(
            "# {}: ok (profile hash {})",
            args.profile.display(),
            profile.hash()
        );
        print!("{}", profile.to_toml());
    }
    Ok(ExitCode::SUCCESS)
}
