//! Seeded synthetic move-and-stop traces — damped sinusoids whose frequency falls with the held
//! mass — for tests and benchmarks that must not depend on the physics simulation. They are a
//! stand-in with the right shape (length, rate, channels, quantisation), not a model of the rig.

use crate::profile::Profile;
use crate::rig::GraspPose;
use crate::rng::Rng;
use crate::trace::Trace;
use crate::trapezoid::Trapezoid;

/// Ringing frequency for a class, Hz: ≈ 20 Hz empty, lower as bolts load the fingertip.
pub fn ring_hz(count: u32) -> f64 {
    match count {
        0 => 16.0,
        1 => 11.0,
        _ => 8.0,
    }
}

/// One trace of the profile's move-and-stop window: each acceleration change of the trapezoid
/// kicks a damped sinusoid on t2 of both fingers; frequency and amplitude jitter per seed, the
/// pose shifts them a little, and the TK-01 noise and 0.1° quantisation are applied.
pub fn trace(profile: &Profile, count: u32, pose: Option<GraspPose>, seed: u64) -> Trace {
    let mut rng = Rng::new(seed);
    let period = profile.period_s();
    let m = profile.move_stop();
    let n = crate::movestop::window_len(m, period);
    let tz = Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2);
    let t_acc = (m.speed_mm_s / m.accel_mm_s2).min(tz.duration() / 2.0);
    let stop = tz.duration();
    // (time, sign) of each jerk of the hand.
    let kicks = [(0.0, 1.0), (t_acc, -1.0), (stop - t_acc, -1.0), (stop, 1.0)];
    let pose_shift = match pose {
        Some(GraspPose::ShaftVertical) => -0.8,
        Some(GraspPose::HeadVertical) => 0.4,
        _ => 0.0,
    };
    let f = ring_hz(count) * (1.0 + 0.04 * rng.normal()) + pose_shift;
    let amp = 1.2 * (1.0 + 0.1 * rng.normal()) * (1.0 + 0.15 * count.min(2) as f64);
    let tau = 0.12 * (1.0 + 0.1 * rng.normal()).max(0.3);
    let s = profile.sensor();
    let step = s.tilt_step_deg;
    let q = |v: f64| (v.clamp(-s.tilt_range_deg, s.tilt_range_deg) / step).round() * step;
    let mut tr = Trace::new(period);
    for k in 1..=n {
        let t = k as f64 * period;
        let mut v = 0.0;
        for (t0, sign) in kicks {
            if t >= t0 {
                let d = t - t0;
                v += sign * amp * (-d / tau).exp() * (std::f64::consts::TAU * f * d).sin();
            }
        }
        let t21 = q(v + s.tilt_noise_deg * rng.normal());
        let t22 = q(0.9 * v + s.tilt_noise_deg * rng.normal());
        let t11 = q(s.tilt_noise_deg * rng.normal());
        let t12 = q(s.tilt_noise_deg * rng.normal());
        let d = (s.depression_rest_mm / s.depression_step_mm).round() * s.depression_step_mm;
        tr.t.push(t);
        tr.rows.push([t11, t12, t21, t22, d, d]);
    }
    tr
}
