//! The paper's "move and stop" excitation (§III-E): from rest, accelerate along the hand axis to
//! the set speed, travel the distance, stop — and record the six channels while the fingertips
//! (and whatever they hold) ring on the compliant sheets. Rig-independent.

use crate::motion::dwell;
use crate::pose::Pose;
use crate::profile::{Axis, MoveStopSection};
use crate::rig::{Rig, RigError};
use crate::sensor::Sample;
use crate::trace::Trace;
use crate::trapezoid::Trapezoid;

/// Run the move-and-stop from the hand's current pose. The trace starts at the first sample of
/// the move and lasts `window_s`; `on_sample` sees every sample including the quiet lead-in.
/// Returns the trace and the pose the hand ends at.
pub fn move_and_stop(
    rig: &mut dyn Rig,
    cfg: &MoveStopSection,
    start: Pose,
    period_s: f64,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<(Trace, Pose), RigError> {
    rig.servo(start)?;
    dwell(rig, cfg.pre_s, period_s, on_sample)?;
    let profile = Trapezoid::new(cfg.distance_mm, cfg.speed_mm_s, cfg.accel_mm_s2);
    let end = match cfg.axis {
        Axis::X => start.translated_local(cfg.distance_mm, 0.0, 0.0),
        Axis::Y => start.translated_local(0.0, cfg.distance_mm, 0.0),
    };
    let n = (cfg.window_s / period_s).round() as u64;
    let mut trace = Trace::new(period_s);
    for k in 1..=n {
        let s = (profile.position(k as f64 * period_s) / cfg.distance_mm).min(1.0);
        rig.servo(start.lerp(&end, s))?;
        let sample = rig.next_sample()?;
        on_sample(&sample);
        trace.push(&sample);
    }
    Ok((trace, end))
}

/// Samples in the recorded window for a profile (for sizing buffers and FFTs).
pub fn window_len(cfg: &MoveStopSection, period_s: f64) -> usize {
    (cfg.window_s / period_s).round() as usize
}
