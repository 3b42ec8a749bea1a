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
    let until = &mut |s: &Sample, _: &dyn Rig| {
        on_sample(s);
        false
    };
    Ok(move_linear_until(rig, from, to, v_max, accel, period_s, until)?.0)
}

/// [`move_linear`] that `stop` may cut short: `stop` sees every sample (and the rig, to read
/// its jaws), and once it returns true
/// the move brakes at `accel` from its current speed and ends where it halts. Returns the last commanded pose
/// and whether `stop` ended the move.
pub fn move_linear_until(
    rig: &mut dyn Rig,
    from: Pose,
    to: Pose,
    v_max: f64,
    accel: f64,
    period_s: f64,
    stop: &mut dyn FnMut(&Sample, &dyn Rig) -> bool,
) -> Result<(Pose, bool), RigError> {
    let dist = from.step_mm(&to);
    let profile = Trapezoid::new(dist, v_max, accel);
    let steps = (profile.duration() / period_s).ceil() as u64;
    let at = |x: f64| {
        if dist > 0.0 {
            from.lerp(&to, (x / dist).min(1.0))
        } else {
            to
        }
    };
    for k in 1..=steps {
        let t = k as f64 * period_s;
        rig.servo(at(profile.position(t)))?;
        let sample = rig.next_sample()?;
        if stop(&sample, &*rig) && k < steps {
            let (mut x, mut v) = (profile.position(t), profile.velocity(t));
            while v > 0.0 && x < dist {
                v = (v - accel * period_s).max(0.0);
                x = (x + v * period_s).min(dist);
                rig.servo(at(x))?;
                let sample = rig.next_sample()?;
                stop(&sample, &*rig);
            }
            return Ok((at(x), true));
        }
    }
    rig.servo(to)?;
    Ok((to, false))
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
