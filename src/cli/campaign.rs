//! `ffpick campaign`: run (or resume) an N-task campaign into a record folder and print the
//! paper's Table II row.

use anyhow::Context;
use ffpick::app::Workspace;
use ffpick::campaign::shard::Shard;
use ffpick::campaign::{CampaignControl, CampaignError, RigFactory, RigFaultEnd, TaskRecord};
use ffpick::counting::CountEstimator;
use ffpick::profile::{Profile, RigKind};
use ffpick::records::{self, Start};
use ffpick::rig::Rig;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    pub action: Option<Action>,
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Number of tasks (default: the profile's campaign.trials).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Campaign seed (default: the profile's campaign.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Settle the simulated pile from this seed instead of the profile's rig.sim.seed: another
    /// pile of the same bolts (the campaign seed draws only start points and noise).
    #[arg(long)]
    pub pile: Option<u64>,
    /// Change one profile value, SECTION.KEY=VALUE (a TOML value, e.g. `rig.sim.bolts=120` or
    /// `finger.tip_size_mm=[20.0,1.0,25.0]`; repeatable): the record stores the profile as run.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// 5-DoF control only (paper Table II's first condition).
    #[arg(long)]
    pub no_estimation: bool,
    /// Parallel tasks (simulated rig).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Record folder (default: recordings/campaigns/<generated name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Carry on an interrupted campaign from its record folder (its stored profile, seed and
    /// condition are used; --profile, --trials, --seed, --pile, --set, --no-estimation and --out
    /// are ignored).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// First run: every move at PCT % of its speed, the move-and-stop too; the record is marked
    /// a rehearsal, not a measurement.
    #[arg(long, value_name = "PCT")]
    pub dry_run: Option<f64>,
    /// First run: stop before each phase, say where the next move goes, wait for Enter (`a` and
    /// Enter aborts and retracts).
    #[arg(long)]
    pub step: bool,
    /// First run: everything but closing the jaws.
    #[arg(long)]
    pub air: bool,
    /// Real rig: read the technician's answers to "what landed in the output bin?" from this
    /// file (one per line: 0, 1, 2+, an empty line accepts the pipeline's reading unverified, s
    /// skips, q stops) instead of asking on the terminal after each task.
    #[arg(long)]
    pub answers: Option<PathBuf>,
    /// Run only shard K of N (0 ≤ K < N) of the campaign's tasks into its own record; join the
    /// shards with `ffpick campaign merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Join the shard records of one campaign (`--shard K/N`) into the whole campaign's record.
    Merge(MergeArgs),
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shard record folders (all N of them, any order).
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged record's folder (must not hold a record).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let dirs: Vec<&std::path::Path> = args.shards.iter().map(PathBuf::as_path).collect();
    let rec = records::merge(&dirs, &args.out)?;
    let summary = rec.summary();
    if args.json {
        println!("{}", summary.to_json_line());
    } else {
        print!("{}", summary.to_text(&condition_label(&rec.profile)));
        println!(
            "record: {} ({} shards merged)",
            args.out.display(),
            dirs.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn condition_label(profile: &Profile) -> String {
    let cond = if profile.campaign().estimation {
        "5-DoF control + estimation"
    } else {
        "5-DoF control only"
    };
    format!("{} — {cond}", profile.object().name)
}

/// The count estimator a profile asks for (none for 5-DoF-only campaigns).
pub fn load_estimator(profile: &Profile) -> anyhow::Result<Option<Box<dyn CountEstimator>>> {
    if !profile.campaign().estimation {
        return Ok(None);
    }
    estimator_for(profile).map(Some)
}

fn estimator_for(profile: &Profile) -> anyhow::Result<Box<dyn CountEstimator>> {
    let missing = || {
        format!(
            "estimation needs the trained model {} (train it with `ffpick train --profile {}`, or \
             run with --no-estimation){}",
            profile.estimator().model,
            profile.source.display(),
            ffpick::app::train::own_model_hint(profile)
        )
    };
    let model = ffpick::app::train::load_model(profile)
        .with_context(missing)?
        .with_context(missing)?;
    Ok(Box::new(model))
}

/// One rig per worker for the profile's rig kind, each behind the safety guard.
pub fn rig_factory(profile: &Profile) -> anyhow::Result<Box<RigFactory<'static>>> {
    if profile.rig().kind == RigKind::Sim {
        // Fail early, with the profile named, rather than once per worker (this also settles and
        // caches the pile the workers share).
        ffpick::rigs::open(profile)?;
    }
    Ok(ffpick::rigs::factory(profile))
}

/// The campaign's rig failed: say which fault and where, print the summary of the tasks that
/// finished and the command that carries the campaign on.
fn ended_by_fault(dir: &Path, f: &RigFaultEnd, json: bool) -> anyhow::Result<ExitCode> {
    eprintln!("ffpick: campaign ended: {f}");
    let rec = records::open(dir).with_context(|| format!("open {}", dir.display()))?;
    let summary = rec.summary();
    if json {
        println!("{}", summary.to_json_line());
    } else {
        print!("{}", summary.to_text(&condition_label(&rec.profile)));
        println!("record: {}", dir.display());
    }
    eprintln!(
        "finished {} of {} tasks; once the rig is fixed, carry on with: ffpick campaign --resume {}",
        rec.tasks.len(),
        rec.manifest.trials,
        dir.display()
    );
    Ok(ExitCode::FAILURE)
}

/// One progress line per finished task.
fn print_task(trials: u32, t: &TaskRecord) {
    let placed = match (t.outcome.placed(), t.outcome.bin_check) {
        (Some(n), _) => n.to_string(),
        (None, Some(c)) => format!("{} (unverified)", c.placed),
        (None, None) => "?".to_string(),
    };
    // Numbered from 0, as in the record, labels.jsonl and `dataset label --task`.
    eprintln!(
        "task {:>4} of {trials}: {:<15} placed {placed}  {:>5.1} s  {} attempt(s)",
        t.index,
        ffpick::app::campaign::end_name(&t.outcome.end),
        t.outcome.time_s,
        t.outcome.attempts.len(),
    );
}

pub fn run(mut args: Args) -> anyhow::Result<ExitCode> {
    if let Some(Action::Merge(m)) = args.action.take() {
        return merge(m);
    }
    let profile = match &args.resume {
        Some(dir) => {
            if args.trials.is_some()
                || args.seed.is_some()
                || args.pile.is_some()
                || !args.set.is_empty()
                || args.no_estimation
                || args.out.is_some()
                || args.shard.is_some()
            {
                eprintln!(
                    "ffpick campaign: --resume uses the record's own settings; other flags ignored"
                );
            }
            let rec = records::open(dir).with_context(|| format!("open {}", dir.display()))?;
            rec.profile
        }
        None => {
            let p = super::load_profile_set(&args.profile, &args.set)?;
            if args.pile.is_some() && p.rig().kind != RigKind::Sim {
                anyhow::bail!(
                    "--pile settles a simulated pile, and {} is not a simulated rig (rig.kind)",
                    args.profile.display()
                );
            }
            p.edited(|r| {
                if let (Some(n), Some(sim)) = (args.pile, r.rig.sim.as_mut()) {
                    sim.seed = n;
                }
                if let Some(t) = args.trials {
                    r.campaign.trials = t;
                }
                if let Some(s) = args.seed {
                    r.campaign.seed = s;
                }
                if args.no_estimation {
                    r.campaign.estimation = false;
                }
            })?
        }
    };
    let profile = match (args.dry_run, &args.resume) {
        (Some(pct), None) => ffpick::rigs::first_run::dry_run(&profile, pct)?,
        _ => profile,
    };
    if let Some(label) = ffpick::rigs::first_run::dry_run_label(&profile) {
        eprintln!("ffpick campaign: {label}");
    }
    let shard = match (&args.resume, args.shard.as_deref()) {
        (None, Some(s)) => Some(Shard::parse(s, profile.campaign().trials)?),
        _ => None,
    };
    let estimator = load_estimator(&profile)?;
    let gate = args.step.then(|| super::first_run::step_gate(&profile));
    let factory =
        ffpick::rigs::first_run::wrap_factory(rig_factory(&profile)?, args.air, gate.clone());
    let (dir, start) = match &args.resume {
        Some(dir) => (dir.clone(), Start::Resume),
        None => {
            let rig = factory().map_err(anyhow::Error::msg)?;
            ffpick::app::campaign::new_record(
                &Workspace::default(),
                &profile,
                estimator.as_deref(),
                rig.describe(),
                args.out.clone(),
                shard,
            )
        }
    };

    let control = CampaignControl::new();
    let _on_signal = {
        let c = Arc::clone(&control);
        ffpick::hw::signals::install();
        ffpick::hw::signals::on_stop(move || c.stop())
    };
    if profile.rig().kind != RigKind::Sim {
        // A real rig has no ground truth: the technician scores each task.
        control.set_verifier(match &args.answers {
            Some(path) => super::bin_answers::scripted(super::bin_answers::read_file(path)?),
            None => super::bin_answers::prompt(),
        });
    } else if args.answers.is_some() {
        anyhow::bail!("--answers scores a real rig's tasks; the simulation knows what landed");
    }
    let trials = profile.campaign().trials;
    let mut on_task = |t: &TaskRecord| print_task(trials, t);
    // The COBOTTA takes one b-CAP connection and there is one arm: tasks run one after another.
    let jobs = if profile.rig().kind == RigKind::Cobotta {
        1
    } else {
        args.jobs.max(1)
    };
    let observe = |_: u64, e: &ffpick::pipeline::Event| {
        if let Some(g) = &gate {
            g.observe(e);
        }
    };
    let run = records::run_campaign(
        &dir,
        start,
        estimator.as_deref(),
        factory.as_ref(),
        jobs,
        &control,
        &mut on_task,
        &observe,
    );
    if run.is_err() && args.step {
        super::first_run::retract_after_abort(&profile);
    }
    let (rec, stopped) = match run {
        Err(records::RecordError::Campaign(CampaignError::RigFault(f))) => {
            return ended_by_fault(&dir, &f, args.json);
        }
        r => r?,
    };
    let summary = rec.labelled_summary()?;
    if args.json {
        println!("{}", summary.to_json_line());
    } else {
        print!("{}", summary.to_text(&condition_label(&profile)));
        println!("record: {}", dir.display());
    }
    if stopped {
        eprintln!(
            "stopped after {} of {trials} tasks; carry on with: ffpick campaign --resume {}",
            rec.tasks.len(),
            dir.display()
        );
        return Ok(ExitCode::from(130));
    }
    Ok(ExitCode::SUCCESS)
}
