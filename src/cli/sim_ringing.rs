//! `ffpick sim ringing`: the ringing the count estimator listens to, per profile, sheet, pose and
//! bolt count — dominant t2 frequency over the first 0.6 s after the stop, 2–20 Hz energy and the
//! t2 peak of a staged move-and-stop.

use ffpick::motion::Trapezoid;
use ffpick::movestop::move_and_stop;
use ffpick::profile::SheetShape;
use ffpick::rig::{Arm, GraspPose, Rig};
use ffpick::sim::SimRig;
use std::path::PathBuf;
use std::process::ExitCode;

/// Power of the mean-removed signal at frequency `f` (a single DFT bin at any frequency, so the
/// peak can be located finer than the FFT's 1/window resolution).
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

pub fn run(profiles: &[PathBuf], bolts: u32) -> anyhow::Result<ExitCode> {
    println!("| profile | sheet | pose | 0 bolts | 1 bolt | 2 bolts |\n|---|---|---|---|---|---|");
    for path in profiles {
        let base = super::load_profile(path)?;
        for sheet in [SheetShape::Bar, SheetShape::Cross] {
            let p = base.edited(|r| {
                r.finger.sheet = sheet;
                r.rig.kind = ffpick::profile::RigKind::Sim;
                if let Some(s) = r.rig.sim.as_mut() {
                    s.bolts = bolts;
                }
            })?;
            let m = p.move_stop();
            let stop = Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2).duration() + 0.03;
            let dt = p.period_s();
            for pose in GraspPose::ALL {
                let mut line = format!("| {} | {sheet:?} | {} |", p.object().name, pose.number());
                for count in 0..=2 {
                    let mut rig = SimRig::new(&p)?;
                    rig.begin_task(1)?;
                    rig.stage_grasp(count, pose)?;
                    let start = rig.pose();
                    let (tr, _) = move_and_stop(&mut rig, m, start, dt, &mut |_| {})?;
                    let held = rig.ground_truth().map_or(0, |t| t.held);
                    let t0 = tr.t[0] + stop;
                    let x: Vec<f64> = tr
                        .rows
                        .iter()
                        .zip(&tr.t)
                        .filter(|(_, t)| **t >= t0 && **t < t0 + 0.6)
                        .map(|(r, _)| 0.5 * (r[2] + r[3]))
                        .collect();
                    let f = (10..=1200)
                        .map(|i| i as f64 * 0.05)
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
    Ok(ExitCode::SUCCESS)
}
