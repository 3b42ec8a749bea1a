//! Speed of the simulated rig: `cargo run --release --example sim_speed [profile] [tasks]`.
use ffpick::profile::Profile;
use ffpick::sim::{SimRig, speed};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("profiles/m6-sim.toml", String::as_str);
    let tasks: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let profile = Profile::load(path)?;
    let s = speed::time_settle(&profile)?;
    println!(
        "settle: {} bolts, {:.2} s simulated in {:.3} s wall, {:.3} s CPU (converged {})",
        s.bolts, s.sim_s, s.wall_s, s.cpu_s, s.converged
    );
    let mut rig = SimRig::new(&profile)?;
    let (mut sim, mut cpu) = (0.0, 0.0);
    for task in 1..=tasks {
        let t = speed::time_task(&mut rig, &profile, task)?;
        println!(
            "task {task}: {:.2} s simulated in {:.3} s wall, {:.3} s CPU = {:.1}x real time; descent {} samples (converged {}); {:?}",
            t.sim_s, t.wall_s, t.cpu_s, t.real_time_factor, t.descent_samples, t.converged, t.truth
        );
        sim += t.sim_s;
        cpu += t.cpu_s;
    }
    println!("mean: {:.1}x real time (CPU) over {tasks} tasks", sim / cpu);
    Ok(())
}
