//! `ffpick sim ringing`: the ringing the count estimator listens to, per profile, sheet, pose and
//! bolt count — dominant t2 frequency over the first 0.6 s after the stop, 2–20 Hz energy and the
//! t2 peak of a move-and-stop staged in the paper's nominal poses (no placement jitter).

use ffpick::estimate::ringing::{after_stop, band_energy, dominant_hz, t2};
use ffpick::movestop::move_and_stop;
use ffpick::profile::SheetShape;
use ffpick::rig::{Arm, GraspPose, Rig};
use std::path::PathBuf;
use std::process::ExitCode;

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
            let dt = p.period_s();
            for pose in GraspPose::ALL {
                let mut line = format!("| {} | {sheet:?} | {} |", p.object().name, pose.number());
                for count in 0..=2 {
                    let mut rig = ffpick::rigs::open_sim(&p)?;
                    rig.begin_task(1)?;
                    rig.inner_mut().stage_nominal(count, pose)?;
                    let start = rig.pose();
                    let (tr, _) = move_and_stop(&mut rig, m, start, dt, &mut |_| {})?;
                    let held = rig.ground_truth().map_or(0, |t| t.held);
                    let x = after_stop(m, &tr);
                    let f = dominant_hz(&x, dt, 0.5, 60.0);
                    let e = band_energy(&x, dt, 2.0, 20.0);
                    let peak = t2(&tr).iter().fold(0f64, |a, v| a.max(v.abs()));
                    let mark = if held == count { "" } else { " (dropped)" };
                    line += &format!(" {f:.2} Hz, E {e:.0}, peak {peak:.1}°{mark} |");
                }
                println!("{line}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
