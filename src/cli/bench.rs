use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer repetitions (a functional check, e.g. under qemu).
    #[arg(long)]
    pub quick: bool,
    /// Print results as JSON.
    #[arg(long)]
    pub json: bool,
    /// M6 profile used for the M6 figures (and the control/estimation ones).
    #[arg(long, default_value = "profiles/m6-sim.toml")]
    pub m6: std::path::PathBuf,
    /// M3 profile used for the M3 figures.
    #[arg(long, default_value = "profiles/m3-sim.toml")]
    pub m3: std::path::PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    use ffpick::bench::*;
    let m6 = super::load_profile(&args.m6)?;
    let _m3 = super::load_profile(&args.m3)?;
    let reps = if args.quick { 3 } else { 9 };
    let mut report = Report {
        machine: machine(),
        quick: args.quick,
        ..Report::default()
    };

    let steps = if args.quick { 20_000 } else { 1_000_000 };
    let mut ns: Vec<f64> = (0..reps).map(|_| control_step_ns(&m6, steps)).collect();
    report.push_goal(
        "control step (Eqs. 1-6)",
        median(&mut ns),
        "ns",
        2000.0,
        true,
    );

    if let Some(mib) = peak_rss_mib() {
        report.push("peak memory", mib, "MiB");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table());
    }
    Ok(ExitCode::SUCCESS)
}
