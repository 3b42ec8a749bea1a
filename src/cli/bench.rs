use anyhow::Context;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer repetitions and smaller jobs (a functional check, e.g. under qemu).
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

fn estimator(p: &ffpick::profile::Profile) -> anyhow::Result<ffpick::estimate::Model> {
    let model = ffpick::estimate::Model::load(&p.estimator().model)
        .with_context(|| format!("bench needs the trained model {}", p.estimator().model))?;
    model.check_compatible(p)?;
    Ok(model)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    use ffpick::bench::*;
    let m6 = super::load_profile(&args.m6)?;
    let m3 = super::load_profile(&args.m3)?;
    let q = args.quick;
    let reps = if q { 3 } else { 9 };
    let mut r = Report {
        machine: machine(),
        quick: q,
        ..Report::default()
    };

    let steps = if q { 20_000 } else { 1_000_000 };
    let mut ns: Vec<f64> = (0..reps).map(|_| control_step_ns(&m6, steps)).collect();
    r.push_goal(
        "control step (Eqs. 1-6)",
        median(&mut ns),
        "ns",
        2000.0,
        true,
    );

    let model6 = estimator(&m6)?;
    let model3 = estimator(&m3)?;
    let calls = if q { 50 } else { 3000 };
    r.push_goal(
        "features + prediction, M6",
        estimation_us(&model6, &m6, calls),
        "us",
        200.0,
        true,
    );
    r.push_goal(
        "features + prediction, M3",
        estimation_us(&model3, &m3, calls),
        "us",
        200.0,
        true,
    );

    let (settle_wall, settle_sim) = settle_secs(&m6)?;
    r.push("settle 60 M6 bolts (wall)", settle_wall, "s");
    r.push("settle 60 M6 bolts (simulated)", settle_sim, "s");

    let tasks = if q { 1 } else { 5 };
    for (name, p, m) in [("M6", &m6, &model6), ("M3", &m3, &model3)] {
        let s = task_speed(p, Some(m), tasks)?;
        let label = format!("full task real-time factor, {name}, 60 bolts");
        r.push_goal(&format!("{label} (CPU)"), s.rtf_cpu, "x", 30.0, false);
        r.push(&format!("{label} (wall)"), s.rtf_wall, "x");
        r.push(
            &format!("mean simulated task time, {name}"),
            s.mean_task_s,
            "s",
        );
    }

    // 60 tasks: the first 20 of campaign seed 1 average 20 s with estimation against 14 s over 200,
    // so a 20-task sample projected a 200-task campaign 40 % too slow.
    let camp_tasks = if q { 2 } else { 60 };
    for jobs in [1, 2] {
        let tpm = campaign_tasks_per_min(&m6, Some(&model6), camp_tasks, jobs)?;
        r.push(
            &format!("campaign throughput, M6, {jobs} job(s)"),
            tpm,
            "tasks/min",
        );
        if jobs == 2 {
            r.push_goal(
                "200-task campaign, 2 jobs (projected)",
                200.0 / tpm,
                "min",
                5.0,
                true,
            );
        }
    }

    let sizes: &[u32] = if q { &[20] } else { &[20, 60, 120, 240] };
    for &n in sizes {
        let p = with_bolts(&m6, n)?;
        let (wall, _) = settle_secs(&p)?;
        r.push(&format!("settle {n} bolts (wall)"), wall, "s");
        let s = task_speed(&p, Some(&model6), tasks.min(3))?;
        r.push(
            &format!("task real-time factor, {n} bolts (CPU)"),
            s.rtf_cpu,
            "x",
        );
    }

    if let Some(mib) = peak_rss_mib() {
        r.push("peak memory", mib, "MiB");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", r.table());
    }
    Ok(ExitCode::SUCCESS)
}
