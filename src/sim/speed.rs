//! Timing helpers for `ffpick bench` (wall-clock lives here, never in the rig's logic): settling a
//! pile, and the thread CPU clock that full tasks (run by the real pipeline) are measured with.

use super::{SimError, pile};
use crate::profile::Profile;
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

/// Thread CPU seconds since `c0` (a [`thread_cpu_s`] reading); 0 where unavailable.
pub fn cpu_since(c0: Option<f64>) -> f64 {
    match (c0, thread_cpu_s()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}
