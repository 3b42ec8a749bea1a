use anyhow::Context;
use ffpick::app::{Workspace, capture};
use ffpick::dataset::{self, Dataset, Plan};
use ffpick::estimate::Origin;
use ffpick::profile::Profile;
use ffpick::rig::{GraspPose, Rig};
use std::path::PathBuf;
use std::process::ExitCode;
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Bolts per sample: 0, 1 or 2. Without it, the next step of the paper's plan.
    #[arg(long)]
    pub count: Option<u32>,
    /// Grasp pose 1–4 (paper Fig. 8) for one-bolt samples; without it, cycled.
    #[arg(long)]
    pub pose: Option<u8>,
    /// Samples to take.
    #[arg(long, default_value_t = 1)]
    pub samples: u32,
    /// Dataset folder under recordings/datasets/ (default: the profile's).
    #[arg(long)]
    pub dataset: Option<String>,
    /// Take samples from blind picks with the profile's pipeline (labelled by the simulation's
    /// ground truth, or by the technician at a prompt), dropping every grasp back.
    #[arg(long, conflicts_with_all = ["count", "pose"])]
    pub from_picks: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    if let Some(c) = args.count {
        anyhow::ensure!(c <= 2, "--count {c}: the classes are 0, 1 and 2 bolts");
    }
    let pose = match args.pose {
        Some(n) => Some(
            GraspPose::from_number(n)
                .with_context(|| format!("--pose {n}: the grasp poses are 1 to 4"))?,
        ),
        None => None,
    };
    let mut ds = Workspace::default().dataset(&profile, args.dataset.as_deref())?;
    // Refused now, before any rig time is spent, if another process writes the dataset.
    ds.lock("capture")?;
    eprintln!(
        "dataset {} ({} samples; paper plan {}/{})",
        ds.dir().display(),
        ds.len(),
        ds.plan().done(),
        ds.plan().target()
    );

    let mut rig: Box<dyn Rig> = ffpick::rigs::open(&profile)?;
    let result = if args.from_picks {
        capture_picks(&args, &profile, &mut ds, rig.as_mut())
    } else {
        capture_loop(&args, &profile, pose, &mut ds, rig.as_mut())
    };
    if let Err(e) = rig.shutdown() {
        eprintln!("warning: rig shutdown: {e}");
    }
    result
}

fn capture_loop(
    args: &Args,
    profile: &Profile,
    pose: Option<GraspPose>,
    ds: &mut Dataset,
    rig: &mut dyn Rig,
) -> anyhow::Result<ExitCode> {
    let placed = capture::origin_for(profile) == Origin::Placed;
    for i in 0..args.samples {
        let Some((count, pose)) = capture::next_request(&ds.plan(), args.count, pose) else {
            eprintln!(
                "the paper's plan is complete ({} samples)",
                ds.plan().done()
            );
            break;
        };
        let what = capture::describe(count, pose);
        if placed {
            eprintln!(
                "sample {}/{}: place {what} between the open fingers, then press Enter \
                 (q + Enter stops)",
                i + 1,
                args.samples
            );
            capture::open_for_placing(rig, profile)?;
            match super::read_answer() {
                Some(l) if l.trim().eq_ignore_ascii_case("q") => break,
                Some(_) => {}
                None => break,
            }
        }
        let c = capture::capture_sample(rig, profile, ds, count, pose, &mut |r| {
            eprintln!(
                "  {} ({}): {}; retrying",
                capture::describe(count, r.pose),
                r.seed,
                r.error
            );
        })?;
        let plan = ds.plan();
        eprintln!(
            "[{}/{}] {what} -> {}   plan {}/{}",
            i + 1,
            args.samples,
            c.meta.file,
            plan.done(),
            plan.target()
        );
    }
    print_plan(&ds.plan());
    Ok(ExitCode::SUCCESS)
}

fn capture_picks(
    args: &Args,
    profile: &Profile,
    ds: &mut Dataset,
    rig: &mut dyn Rig,
) -> anyhow::Result<ExitCode> {
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut ask = || match super::ask_count("how many bolts are in the gripper?") {
        super::Count::Is(n) => Some(n),
        super::Count::Skip => None,
        super::Count::Stop => {
            stop.store(true, std::sync::atomic::Ordering::SeqCst);
            None
        }
    };
    let total = args.samples;
    let mut n = 0u32;
    let mut on_sample = |m: &dataset::SampleMeta| {
        n += 1;
        let outcome = m.labels.outcome.map_or("-", |o| o.name());
        eprintln!(
            "[{n}/{total}] picked, {} bolt(s) ({outcome}) -> {}",
            m.labels.count, m.file
        );
    };
    let labeller: Option<&mut dataset::PickLabeller<'_>> = Some(&mut ask);
    let r = capture::capture_picks(rig, profile, ds, total, labeller, &stop, &mut on_sample)?;
    eprintln!(
        "{} picked samples from {} pick tasks ({} not labelled)",
        r.added, r.tasks, r.unlabelled
    );
    print_picked_plan(&dataset::PickedPlan::of(ds.entries()));
    Ok(ExitCode::SUCCESS)
}

fn print_picked_plan(p: &dataset::PickedPlan) {
    eprintln!(
        "picked samples per class (paper plan: {} staged per class):",
        p.per_class
    );
    for (k, name) in ["0 bolts", "1 bolt", "2 bolts"].iter().enumerate() {
        eprintln!(
            "  {name:<8} picked {:>3}  staged {:>3}  target {}",
            p.picked[k], p.staged[k], p.per_class
        );
    }
    eprintln!(
        "class 2: {} more staged 2-bolt samples fill it (`ffpick capture --count 2`)",
        p.staged_two_needed()
    );
}

fn print_plan(plan: &Plan) {
    eprintln!("plan progress:");
    for c in &plan.cells {
        eprintln!("  {:<18} {:>2}/{}", c.label(), c.done, c.target);
    }
}
