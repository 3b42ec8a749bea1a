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
    /// Label a real-rig campaign's move-and-stops with the technician's counts (written to the
    /// record's traces/labels.jsonl, which `dataset add --from-campaign` reads).
    Label(LabelArgs),
    /// Take the newest sample out of a dataset (its file is moved to the dataset's discarded/,
    /// and `undo-discard` puts it back).
    Discard(PickArgs),
    /// Put the most recently discarded sample back (file and manifest line as they were).
    UndoDiscard(PickArgs),
}

#[derive(Debug, clap::Args)]
pub struct PickArgs {
    /// Profile file (TOML) whose estimator.dataset is meant.
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Dataset folder under recordings/datasets/ (default: the profile's).
    #[arg(long)]
    pub dataset: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct LabelArgs {
    /// Campaign record folder (recordings/campaigns/NAME).
    #[arg(long)]
    pub from_campaign: PathBuf,
    /// Task index as in the record (tasks.jsonl, traces/tNNNNN-…); with --attempt and --count
    /// it labels that one attempt, without them every unlabelled attempt is asked in turn.
    #[arg(long, requires_all = ["attempt", "count"])]
    pub task: Option<u64>,
    /// Attempt number (1-based) within the task.
    #[arg(long, requires_all = ["task", "count"])]
    pub attempt: Option<u32>,
    /// Bolts that were in the gripper at the move-and-stop: 0, 1 or 2 (two or more).
    #[arg(long, requires_all = ["task", "attempt"])]
    pub count: Option<u32>,
}

#[derive(Debug, clap::Args)]
pub struct AddArgs {
    /// Campaign record folder (recordings/campaigns/NAME).
    #[arg(long)]
    pub from_campaign: PathBuf,
    /// Dataset folder under recordings/datasets/ (default: the campaign profile's).
    #[arg(long)]
    pub dataset: Option<String>,
    /// Add only the move-and-stops with these counts (0, 1, 2 = two or more; comma-separated),
    /// e.g. `--counts 2` to mine a long campaign for its rare doubles.
    #[arg(long, value_delimiter = ',', value_parser = clap::value_parser!(u32).range(0..=2))]
    pub counts: Vec<u32>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Command::Add(a) => add(a),
        Command::Label(a) => label(a),
        Command::Discard(a) => discard(a, false),
        Command::UndoDiscard(a) => discard(a, true),
    }
}

fn discard(args: PickArgs, undo: bool) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    let mut ds = Workspace::default().existing_dataset(&profile, args.dataset.as_deref())?;
    if undo {
        let back = capture::undo_discard(&mut ds)?;
        println!(
            "dataset {}: {} ({} bolt(s)) is back; {} samples now",
            ds.name(),
            back.file,
            back.labels.count,
            ds.len()
        );
    } else {
        let gone = capture::discard_last(&mut ds)?;
        println!("{}", capture::discard_message(&ds, &gone));
    }
    Ok(ExitCode::SUCCESS)
}

fn label(args: LabelArgs) -> anyhow::Result<ExitCode> {
    let record = &args.from_campaign;
    if let (Some(task), Some(attempt), Some(count)) = (args.task, args.attempt, args.count) {
        capture::label_attempt(record, task, attempt, count)?;
        println!("task {task} attempt {attempt}: {count} bolt(s)");
        return Ok(ExitCode::SUCCESS);
    }
    let todo = capture::unlabelled_attempts(record)?;
    eprintln!(
        "{}: {} move-and-stops without a label",
        record.display(),
        todo.len()
    );
    let mut labelled = 0;
    for m in &todo {
        let q = format!(
            "task {} attempt {} (estimated {}): how many bolts were in the gripper?",
            m.task, m.attempt, m.estimated
        );
        match super::ask_count(&q) {
            super::Count::Is(n) => {
                capture::label_attempt(record, m.task, m.attempt, n)?;
                labelled += 1;
            }
            super::Count::Skip => {}
            super::Count::Stop => break,
        }
    }
    println!(
        "{labelled} of {} attempts labelled; `ffpick dataset add --from-campaign {}` adds them",
        todo.len(),
        record.display()
    );
    Ok(ExitCode::SUCCESS)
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
    let r = if args.counts.is_empty() {
        capture::add_campaign(&mut ds, &args.from_campaign)?
    } else {
        capture::add_campaign_counts(&mut ds, &args.from_campaign, &args.counts)?
    };
    println!(
        "dataset {}: added {} picked samples from {} ({} already there, {} unlabelled, {} \
         without a kept trace, {} of other counts); {} samples now",
        ds.dir().display(),
        r.added,
        args.from_campaign.display(),
        r.already,
        r.unlabelled,
        r.missing,
        r.other_count,
        ds.len()
    );
    Ok(ExitCode::SUCCESS)
}
