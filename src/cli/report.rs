use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Campaign record folder.
    pub dir: PathBuf,
    /// Draw the task-time histogram and confusion matrix to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    super::not_built("report")
}
