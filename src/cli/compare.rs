//! `ffpick compare A B`: two campaign records of the same tasks, compared pair by pair
//! (`campaign::compare`): McNemar for success, a paired bootstrap for time and attempts.

use anyhow::Context;
use ffpick::campaign::compare::{Targets, compare};
use ffpick::records::{self, Record};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The first campaign record folder (A).
    pub a: PathBuf,
    /// The second campaign record folder (B); differences are B − A.
    pub b: PathBuf,
    /// A success difference worth detecting, in points (plans the tasks needed).
    #[arg(long, default_value_t = 5.0)]
    pub success_points: f64,
    /// A mean task-time difference worth detecting, s.
    #[arg(long, default_value_t = 0.5)]
    pub time_s: f64,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Why two records are not the same tasks, if they are not: the campaign seed draws each task's
/// start points and noise, and a simulated pile is settled from its own seed and bolt count.
fn same_tasks(a: &Record, b: &Record) -> Result<(), String> {
    if a.manifest.seed != b.manifest.seed {
        return Err(format!(
            "campaign seeds differ ({} and {})",
            a.manifest.seed, b.manifest.seed
        ));
    }
    let pile = |r: &Record| r.profile.rig().sim.as_ref().map(|s| (s.seed, s.bolts));
    if pile(a) != pile(b) {
        return Err(format!(
            "piles differ (seed, bolts: {:?} and {:?})",
            pile(a),
            pile(b)
        ));
    }
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let open = |d: &PathBuf| records::open(d).with_context(|| format!("open {}", d.display()));
    let (a, b) = (open(&args.a)?, open(&args.b)?);
    if let Err(why) = same_tasks(&a, &b) {
        anyhow::bail!(
            "{} and {} are not the same tasks: {why}; run both with the same --seed and --pile",
            args.a.display(),
            args.b.display()
        );
    }
    let targets = Targets {
        success: args.success_points / 100.0,
        time_s: args.time_s,
        ..Targets::default()
    };
    let c = compare(&a.tasks, &b.tasks, targets)?;
    if args.json {
        println!("{}", serde_json::to_string(&c)?);
    } else {
        println!("A {}\nB {}", args.a.display(), args.b.display());
        if a.tasks.len() != b.tasks.len() {
            println!(
                "(A has {} tasks, B {}: the first {} are compared)",
                a.tasks.len(),
                b.tasks.len(),
                c.tasks
            );
        }
        print!("{}", c.to_text());
    }
    Ok(ExitCode::SUCCESS)
}
