//! Timing helpers for `ffpick bench` (wall-clock lives here, never in the rig's logic): settling a
//! pile, and one full scripted pick task — descend with the paper's feedback, grasp, lift,
//! move-and-stop, carry to the output bin, release.

use super::{SimError, SimRig, pile};
use crate::control::{Convergence, feedback};
use crate::motion::{dwell, move_linear};
use crate::movestop::move_and_stop;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Arm, Gripper, GroundTruth, Rig, RigError, SensorStream};
use std::time::Instant;

/// CPU time of the calling thread, s (Linux `/proc/thread-self/schedstat`); `None` elsewhere.
/// On a loaded machine this, not wall time, measures the simulation's own cost.
pub fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SettleTiming {
    pub bolts: usize,
    pub sim_s: f64,
    pub wall_s: f64,
    /// Thread CPU seconds (0 where unavailable).
    pub cpu_s: f64,
    pub converged: bool,
}

/// Settle the profile's pile once, uncached, and time it.
pub fn time_settle(profile: &Profile) -> Result<SettleTiming, SimError> {
    let sim = profile
        .rig()
        .sim
        .clone()
        .ok_or_else(|| SimError::NoSimSection(profile.source.display().to_string()))?;
    let t0 = Instant::now();
    let c0 = thread_cpu_s();
    let snap = pile::settle(
        profile.object(),
        [&profile.rig().bin, &profile.rig().output_bin],
        &sim,
    );
    Ok(SettleTiming {
        bolts: snap.stats.bolts,
        sim_s: snap.stats.settle_s,
        wall_s: t0.elapsed().as_secs_f64(),
        cpu_s: cpu_since(c0),
        converged: snap.stats.converged,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskTiming {
    /// Simulated seconds of the task.
    pub sim_s: f64,
    pub wall_s: f64,
    /// Thread CPU seconds (0 where unavailable).
    pub cpu_s: f64,
    /// Simulated seconds per CPU second (per wall second where CPU time is unavailable).
    pub real_time_factor: f64,
    /// Samples until the descent converged (or the timeout).
    pub descent_samples: u64,
    pub converged: bool,
    pub truth: GroundTruth,
}

/// One full scripted pick task on a rig whose pile is already settled (construct the rig first
/// so the settle is not timed here).
pub fn time_task(
    rig: &mut SimRig,
    profile: &Profile,
    task_seed: u64,
) -> Result<TaskTiming, RigError> {
    let t0 = Instant::now();
    let c0 = thread_cpu_s();
    rig.begin_task(task_seed)?;
    let k = profile.control();
    let g = profile.grasp();
    let period = profile.period_s();
    let mut none = |_: &crate::sensor::Sample| {};
    rig.open_to(g.open_width_mm, 60.0)?;
    // Descent with Eqs. 1–5 until d1 + d2 sits at d_ref.
    let mut target = rig.pose();
    let mut conv = Convergence::default();
    let mut n = 0u64;
    let max = (k.feedback_timeout_s / period) as u64;
    let mut converged = false;
    while n < max {
        let s = rig.next_sample()?;
        n += 1;
        if conv.update(&s, k) {
            converged = true;
            break;
        }
        target = feedback(&s, k, period).apply(&target);
        rig.servo(target)?;
    }
    rig.grip(g.close_force_n, g.close_speed_mm_s)?;
    let mut waited = 0;
    while rig.jaws_busy() && waited < 400 {
        rig.next_sample()?;
        waited += 1;
    }
    let up = Pose {
        z: target.z + g.lift_mm,
        ..target
    };
    move_linear(
        rig,
        target,
        up,
        g.lift_speed_mm_s,
        1000.0,
        period,
        &mut none,
    )?;
    // The excitation centred on the pick spot, so it stays inside the workspace.
    let half = profile.move_stop().distance_mm / 2.0;
    let back = up.translated_local(-half, 0.0, 0.0);
    move_linear(rig, up, back, 100.0, 1000.0, period, &mut none)?;
    let (_, end) = move_and_stop(rig, profile.move_stop(), back, period, &mut none)?;
    let out = &profile.rig().output_bin;
    let over = Pose {
        x: out.center_mm[0],
        y: out.center_mm[1],
        z: out.center_mm[2] + out.size_mm[2] + 40.0,
        ..end
    };
    let v = profile.safety().max_speed_mm_s * 0.8;
    move_linear(rig, end, over, v, 2000.0, period, &mut none)?;
    rig.open_to(g.open_width_mm, 60.0)?;
    dwell(rig, 0.8, period, &mut none)?;
    let sim_s = rig.time_s();
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = cpu_since(c0);
    let cost = if cpu_s > 0.0 { cpu_s } else { wall_s };
    Ok(TaskTiming {
        sim_s,
        wall_s,
        cpu_s,
        real_time_factor: sim_s / cost.max(1e-9),
        descent_samples: n,
        converged,
        truth: rig.ground_truth().unwrap_or_default(),
    })
}

fn cpu_since(c0: Option<f64>) -> f64 {
    match (c0, thread_cpu_s()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}
