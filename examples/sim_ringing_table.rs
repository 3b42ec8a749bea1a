//! The ringing the count estimator listens to, per bolt, sheet and pose: dominant t2 frequency
//! over the first 0.6 s after the stop, 2–20 Hz energy and the t2 peak of a staged
//! move-and-stop. `cargo run --release --example sim_ringing_table`.
use ffpick::motion::Trapezoid;
use ffpick::movestop::move_and_stop;
use ffpick::profile::{Profile, SheetShape};
use ffpick::rig::{Arm, GraspPose, Rig};
use ffpick::sim::SimRig;

fn power_at(x: &[f64], dt: f64, f: f64) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let a = std::f64::consts::TAU * f * k as f64 * dt;
        re += (v - mean) * a.cos();
        im -= (v - mean) * a.sin();
    }
    re * re + im * im
}

fn main() -> anyhow::Result<()> {
    println!("| profile | sheet | pose | 0 bolts | 1 bolt | 2 bolts |\n|---|---|---|---|---|---|");
    for name in ["m6-sim", "m3-sim"] {
        for sheet in [SheetShape::Bar, SheetShape::Cross] {
            let p = Profile::load(format!("profiles/{name}.toml"))?.edited(|r| {
                r.finger.sheet = sheet;
                if let Some(s) = r.rig.sim.as_mut() {
                    s.bolts = 4;
                }
            })?;
            let m = p.move_stop();
            let stop = Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2).duration() + 0.03;
            for pose in GraspPose::ALL {
                let mut line = format!("| {name} | {sheet:?} | {} |", pose.number());
                for count in 0..=2 {
                    let mut rig = SimRig::new(&p)?;
                    rig.begin_task(1)?;
                    rig.stage_grasp(count, pose)?;
                    let start = rig.pose();
                    let (tr, _) = move_and_stop(&mut rig, m, start, p.period_s(), &mut |_| {})?;
                    let held = rig.ground_truth().map_or(0, |t| t.held);
                    let t0 = tr.t[0] + stop;
                    let x: Vec<f64> = tr
                        .rows
                        .iter()
                        .zip(&tr.t)
                        .filter(|(_, t)| **t >= t0 && **t < t0 + 0.6)
                        .map(|(r, _)| 0.5 * (r[2] + r[3]))
                        .collect();
                    let dt = p.period_s();
                    let scan: Vec<f64> = (10..=1200).map(|i| i as f64 * 0.05).collect();
                    let f = scan
                        .iter()
                        .copied()
                        .max_by(|a, b| power_at(&x, dt, *a).total_cmp(&power_at(&x, dt, *b)))
                        .unwrap_or(0.0);
                    let e: f64 = (8..=80).map(|i| power_at(&x, dt, i as f64 * 0.25)).sum();
                    let peak = tr
                        .rows
                        .iter()
                        .fold(0f64, |a, r| a.max((0.5 * (r[2] + r[3])).abs()));
                    let mark = if held == count { "" } else { " (dropped)" };
                    line += &format!(" {f:.2} Hz, E {e:.0}, peak {peak:.1}°{mark} |");
                }
                println!("{line}");
            }
        }
    }
    Ok(())
}
