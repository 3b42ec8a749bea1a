//! Trajectories streamed to [`crate::rig::Arm::servo`] one sample at a time: straight moves
//! (approach, lift, transport, and the move-and-stop excitation) on a [`Trapezoid`] speed profile,
//! and dwells. The speed profile itself lives in the dependency-free [`crate::trapezoid`], which
//! the profile validator uses too.

use crate::pose::Pose;
use crate::rig::{Rig, RigError};
use crate::sensor::Sample;
use crate::trapezoid::Trapezoid;

/// Stream a straight move from `from` to `to` (position and angles interpolated together) at
/// `v_max` mm/s and `accel` mm/s², one set-point per sample; `on_sample` sees every sample.
/// Returns the last commanded pose.
pub fn move_linear(
    rig: &mut dyn Rig,
    from: Pose,
    to: Pose,
    v_max: f64,
    accel: f64,
    period_s: f64,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<Pose, RigError> {
    let dist = from.step_mm(&to);
    let profile = Trapezoid::new(dist, v_max, accel);
    let steps = (profile.duration() / period_s).ceil() as u64;
    for k in 1..=steps {
        let s = if dist > 0.0 {
            profile.position(k as f64 * period_s) / dist
        } else {
            1.0
        };
        rig.servo(from.lerp(&to, s.min(1.0)))?;
        let sample = rig.next_sample()?;
        on_sample(&sample);
    }
    rig.servo(to)?;
    Ok(to)
}

/// Hold the current set-point for `seconds`, passing every sample to `on_sample`.
pub fn dwell(
    rig: &mut dyn Rig,
    seconds: f64,
    period_s: f64,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<Option<Sample>, RigError> {
    let n = (seconds / period_s).round() as u64;
    let mut last = None;
    for _ in 0..n {
        let s = rig.next_sample()?;
        on_sample(&s);
        last = Some(s);
    }
    Ok(last)
}
