use ffpick::app::{Workspace, capture};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Append an estimation campaign's move-and-stop traces, labelled, as picked samples.
    Add(AddArgs),
}

#[derive(Debug, clap::Args)]
pub struct AddArgs {
    /// Campaign record folder (recordings/campaigns/NAME).
    #[arg(long)]
    pub from_campaign: PathBuf,
    /// Dataset folder under recordings/datasets/ (default: the campaign profile's).
    #[arg(long)]
    pub dataset: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Command::Add(a) => add(a),
    }
}

fn add(args: AddArgs) -> anyhow::Result<ExitCode> {
    let name = match args.dataset {
        Some(n) => n,
        None => {
            let rec = ffpick::records::open(&args.from_campaign)?;
            rec.profile.estimator().dataset.clone()
        }
    };
    let mut ds = Workspace::default().dataset_named(&name)?;
    let r = capture::add_campaign(&mut ds, &args.from_campaign)?;
    println!(
        "dataset {}: added {} picked samples from {} ({} already there, {} unlabelled, {} \
         without a kept trace); {} samples now",
        ds.dir().display(),
        r.added,
        args.from_campaign.display(),
        r.already,
        r.unlabelled,
        r.missing,
        ds.len()
    );
    Ok(ExitCode::SUCCESS)
}
