//! `ffpick vs-direct --profile P --trials N --seed S`: the same tasks directly on the simulation
//! and through the virtual COBOTTA (scored from its truth), printed task by task with both
//! Table II rows.

use ffpick::app::vs_direct::{Options, Side, compare_text, vs_direct};
use ffpick::campaign::TaskRecord;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A COBOTTA profile (its [rig.sim] is the virtual COBOTTA's world and the direct run's).
    #[arg(long, default_value = "profiles/m6-cobotta.toml")]
    pub profile: PathBuf,
    /// Number of tasks (default: the profile's campaign.trials).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Campaign seed (default: the profile's campaign.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Change one profile value, SECTION.KEY=VALUE (as `campaign --set`; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// 5-DoF control only (no count model needed).
    #[arg(long)]
    pub no_estimation: bool,
    /// The virtual COBOTTA's time scale (1 is real time).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// The client's sensor watchdog, ms (default: the profile's; a loaded host needs slack).
    #[arg(long)]
    pub watchdog_ms: Option<f64>,
    /// Folder of both records (default: recordings/campaigns/vs-direct-<generated name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.speed.is_finite() && args.speed > 0.0 && args.speed <= 100.0,
        "--speed must be in (0, 100]"
    );
    if let Some(w) = args.watchdog_ms {
        anyhow::ensure!(w.is_finite() && w > 0.0, "--watchdog-ms must be positive");
    }
    let profile = super::load_profile_set(&args.profile, &args.set)?.edited(|r| {
        if let Some(t) = args.trials {
            r.campaign.trials = t;
        }
        if let Some(s) = args.seed {
            r.campaign.seed = s;
        }
        if args.no_estimation {
            r.campaign.estimation = false;
        }
    })?;
    anyhow::ensure!(
        profile.rig().cobotta.is_some() && profile.rig().sim.is_some(),
        "{} needs a [rig.cobotta] and a [rig.sim] table",
        args.profile.display()
    );
    let estimator = super::campaign::load_estimator(&profile)?;
    let out = args.out.clone().unwrap_or_else(|| {
        ffpick::app::Workspace::default().campaigns().join(format!(
            "vs-direct-{}",
            ffpick::records::default_name(&profile)
        ))
    });
    let opts = Options {
        speed: args.speed,
        watchdog_ms: args.watchdog_ms,
        out: out.clone(),
    };
    let trials = profile.campaign().trials;
    let mut on_task = |side: Side, t: &TaskRecord| {
        eprintln!(
            "{:<7} task {:>4}/{trials}: {:<15} placed {}  {:>5.1} s  {} attempt(s)",
            match side {
                Side::Direct => "direct",
                Side::Cobotta => "cobotta",
            },
            t.index + 1,
            ffpick::app::campaign::end_name(&t.outcome.end),
            t.outcome
                .placed_true
                .map_or("?".to_string(), |n| n.to_string()),
            t.outcome.time_s,
            t.outcome.attempts.len(),
        );
    };
    let v = vs_direct(&profile, estimator.as_deref(), &opts, &mut on_task)?;
    let cond = if profile.campaign().estimation {
        "5-DoF control + estimation"
    } else {
        "5-DoF control only"
    };
    print!(
        "{}",
        compare_text(&v, &format!("{} — {cond}", profile.object().name))
    );
    println!(
        "records: {}/direct, {}/cobotta",
        out.display(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
