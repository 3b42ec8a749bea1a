use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer repetitions (functional check).
    #[arg(long)]
    pub quick: bool,
    /// Print results as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("bench")
}
