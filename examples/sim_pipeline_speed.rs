//! The real pipeline (5-DoF control, no estimation) on the simulated rig: per-task rig time,
//! CPU time and outcome. `cargo run --release --example sim_pipeline_speed [profile] [tasks]`.
use ffpick::pipeline::run_task;
use ffpick::profile::Profile;
use ffpick::sim::{SimRig, speed::thread_cpu_s};
use std::sync::atomic::AtomicBool;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("profiles/m6-sim.toml", String::as_str);
    let tasks: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let profile = Profile::load(path)?.edited(|r| r.campaign.estimation = false)?;
    let c0 = thread_cpu_s().unwrap_or(0.0);
    let mut rig = SimRig::new(&profile)?;
    println!(
        "rig ready (pile settled) in {:.3} s CPU",
        thread_cpu_s().unwrap_or(0.0) - c0
    );
    let stop = AtomicBool::new(false);
    let (mut sim, mut cpu, mut ok) = (0.0, 0.0, 0);
    for task in 1..=tasks {
        let c = thread_cpu_s().unwrap_or(0.0);
        let out = run_task(&mut rig, &profile, None, task, &stop, &mut |_| {})?;
        let dc = thread_cpu_s().unwrap_or(0.0) - c;
        sim += out.time_s;
        cpu += dc;
        ok += u32::from(out.success() == Some(true));
        println!(
            "task {task}: {:.2} s rig time, {:.3} s CPU = {:.1}x; attempts {}; placed {:?}; end {:?}",
            out.time_s,
            dc,
            out.time_s / dc.max(1e-9),
            out.attempts.len(),
            out.placed_true,
            out.end
        );
    }
    println!(
        "{ok}/{tasks} successes; {:.1}x real time (CPU) overall",
        sim / cpu.max(1e-9)
    );
    Ok(())
}
