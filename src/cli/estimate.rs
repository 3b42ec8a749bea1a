use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file.
    #[arg(long)]
    pub model: PathBuf,
    /// Trace CSV (t_s,t11,t12,t21,t22,d1,d2).
    #[arg(long)]
    pub trace: PathBuf,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("estimate")
}
