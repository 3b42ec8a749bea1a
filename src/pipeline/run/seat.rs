//! Seating the fingertips in the pile (§III-C): blind descent, 5-DoF feedback until every residual
//! of Eqs. 1–5 has settled with both sheets loaded, the close under feedback and the check lift
//! that draws what the jaws hold out of the pile.

use super::moves::jaw_wait_limit_s;
use super::{Halt, Runner, SHUT_WIDTH_MM};
use crate::control::{Convergence, Correction, Seating, feedback};
use crate::grasp::l2_norm;
use crate::pipeline::geometry::clamp_to_bin;
use crate::pipeline::{CLOSE_TRACE_EVERY, CLOSE_TRACE_MAX, Event, Phase};
use crate::pose::Pose;
use crate::rig::{Arm, Gripper};
use crate::sensor::Sample;

/// |t1| above which a fingertip is side-loaded (squeezing something) during the close.
const GRIP_TILT_DEG: f64 = 0.5;

impl Runner<'_> {
    /// One cycle of Eqs. 1–5 on the newest sample: correct the set-point, send it, read the next.
    pub(super) fn feedback_step(&mut self, s: &Sample, blind: bool) -> Result<Sample, Halt> {
        let mut c = feedback(s, self.p.control(), self.p.period_s());
        if blind {
            // Blind descent: straight down at the approach speed until contact. No other DoF, so
            // the ringing left from the approach does not steer the hand before anything is
            // touched; not Eq. 3, whose step on unloaded sheets is fixed by kz·(d_ref − rest).
            c = Correction {
                dz: -self.p.control().approach_speed_mm_s * self.p.period_s(),
                ..Correction::default()
            };
        }
        self.cmd = clamp_to_bin(self.p, c.apply(&self.cmd));
        self.m.servo(self.cmd)?;
        self.tick()
    }

    /// Blind descent then 5-DoF feedback until the tips sit in the pile (every residual of
    /// Eqs. 1–5 inside its tolerance, both sheets loaded) or `control.feedback_timeout_s`.
    pub(super) fn descend(&mut self) -> Result<Seated, Halt> {
        self.enter(Phase::Descent);
        let k = self.p.control().clone();
        let sensor = self.p.sensor().clone();
        let t0 = self.now();
        let mut conv = Convergence::default();
        // Hand height at the first contact; none while the descent is still blind.
        let mut contact_z: Option<f64> = None;
        let mut s = self.last;
        loop {
            s = self.feedback_step(&s, contact_z.is_none())?;
            if contact_z.is_none() && touches(&s, &sensor) {
                let t = self.now();
                let pose = self.cmd;
                contact_z = Some(pose.z);
                self.top_contact_z = Some(self.top_contact_z.map_or(pose.z, |z| z.max(pose.z)));
                self.current().contact_s = Some(t);
                self.m.emit(Event::Contact { t, pose });
                self.enter(Phase::Feedback);
            }
            if let Some(top) = contact_z
                && conv.update(&s, &k, sensor.depression_rest_mm)
            {
                let depth = ((top - self.cmd.z) * 1000.0).round() / 1000.0;
                let a = self.current();
                a.converged = true;
                a.seat_depth_mm = Some(depth);
                break;
            }
            if self.now() - t0 > k.feedback_timeout_s {
                break;
            }
        }
        let (converged, pose) = (self.current().converged, self.cmd);
        if contact_z.is_none() {
            return Ok(Seated::NoContact);
        }
        self.m.emit(Event::Settled { converged, pose });
        if converged {
            Ok(Seated::Yes)
        } else {
            let one_finger = Seating::of(&s, &k, sensor.depression_rest_mm).one_finger();
            Ok(Seated::Timeout { one_finger })
        }
    }

    /// Close in force mode with Eqs. 1–5 still running, so the tips follow the pile surface down
    /// into the gap as they slide inward instead of sliding off the bolts they rest on. Returns
    /// true when d1 + d2 rose past `grasp.ride_margin_mm` over its value at the start (the tip
    /// edges ride up over a bolt and press it down) — the close is abandoned there.
    pub(super) fn close_under_feedback(&mut self) -> Result<Closed, Halt> {
        let g = self.p.grasp().clone();
        let k = self.p.control().clone();
        let rest = self.p.sensor().depression_rest_mm;
        self.m.grip(g.close_force_n, g.close_speed_mm_s)?;
        let limit = g.open_width_mm / g.close_speed_mm_s * 4.0 + 1.0;
        let base = self.last.d_sum();
        let t0 = self.now();
        let mut s = self.last;
        let mut n = 0u64;
        let mut trace = Vec::new();
        let mut rode = false;
        let mut paused = false;
        // Time left for pauses: a tip that finds nothing below it for that long is over a hole.
        let mut pause_left = g.close_pause_s.unwrap_or(f64::INFINITY);
        let period = self.p.period_s();
        loop {
            s = self.feedback_step(&s, false)?;
            if n.is_multiple_of(CLOSE_TRACE_EVERY) && trace.len() < CLOSE_TRACE_MAX {
                trace.push((s.d_sum() * 1000.0).round() / 1000.0);
            }
            n += 1;
            if s.d_sum() - base > g.ride_margin_mm {
                rode = true;
                break;
            }
            // A tip that slid off the bolt it rested on and touches nothing (no press, no side
            // load) waits for Eqs. 3–4 to lower it back onto the pile before the jaws go on.
            let free = |i: usize| {
                s.fingers[i].d <= rest + k.load_margin_mm && s.fingers[i].t1.abs() < GRIP_TILT_DEG
            };
            if paused {
                pause_left -= period;
            }
            let want_pause = (free(0) || free(1)) && pause_left > 0.0;
            if want_pause && !paused && self.m.jaws_busy() {
                let w = self.m.jaw_width();
                self.m.open_to(w, g.close_speed_mm_s)?;
                paused = true;
            } else if !want_pause && paused {
                self.m.grip(g.close_force_n, g.close_speed_mm_s)?;
                paused = false;
            }
            if (!paused && !self.m.jaws_busy()) || self.now() - t0 > limit {
                break;
            }
        }
        self.current().close_sum_mm = trace;
        Ok(if rode {
            Closed::RodeOver
        } else if self.m.jaw_width() <= SHUT_WIDTH_MM {
            Closed::Shut
        } else {
            Closed::Gripping
        })
    }

    /// Close under feedback (after a spread to the straddle width when `spread_first`), then the
    /// check lift up to check 1. A first close that shuts is spread and closed once more when
    /// the profile sets a straddle width.
    pub(super) fn close_and_draw(&mut self, spread_first: bool) -> Result<Drawn, Halt> {
        let g = self.p.grasp().clone();
        let mut closed = match (spread_first, g.straddle_width_mm) {
            (true, Some(w)) => self.spread_and_close(w)?,
            _ => self.close_under_feedback()?,
        };
        if let (false, Closed::Shut, Some(w)) = (spread_first, &closed, g.straddle_width_mm) {
            // The tips met above whatever lay between them, lower than the bolts they rested
            // on: spread a little under feedback so they come down beside it, and close again.
            self.current().straddled = true;
            closed = self.spread_and_close(w)?;
        }
        match closed {
            Closed::RodeOver => return Ok(Drawn::RodeOver),
            Closed::Shut => return Ok(Drawn::Shut),
            Closed::Gripping => {}
        }

        // Check 1 once the tips are just clear of the pile: pressed on it, friction alone
        // deflects the sheets past any threshold a held bolt reaches.
        self.enter(Phase::Lift);
        let close_z = self.cmd.z;
        let clear = Pose {
            z: close_z + g.check_lift_mm,
            ..self.cmd
        };
        // The force-mode jaws keep closing on a squeeze that fades, so jaws shut with unloaded
        // sheets on the way up mean the squeeze was the pile's, not a bolt's.
        let threshold = g.l2_threshold;
        let mut shut = |s: &Sample, width: f64| width <= SHUT_WIDTH_MM && l2_norm(s) <= threshold;
        // The slow part draws the bolt out of the pile; once it is out, the rest may be faster.
        let slow_mm = g.check_lift_slow_mm.unwrap_or(g.check_lift_mm);
        let drawn = Pose {
            z: close_z + slow_mm,
            ..self.cmd
        };
        let tips_met = self.line_until(drawn, g.check_lift_speed_mm_s, &mut shut)?
            || self.line_until(clear, g.lift_speed_mm_s, &mut shut)?;
        let after_close = self.check(1)?;
        self.current().grip_width_mm = Some((self.m.jaw_width() * 100.0).round() / 100.0);
        Ok(if tips_met && after_close <= threshold {
            let up = ((self.cmd.z - close_z) * 100.0).round() / 100.0;
            self.current().lift_shut_mm.get_or_insert(up);
            Drawn::ShutOnLift { close_z }
        } else {
            Drawn::Clear { after_close }
        })
    }

    /// [`Self::spread_under_feedback`] to `width`, then close under feedback once more.
    fn spread_and_close(&mut self, width: f64) -> Result<Closed, Halt> {
        self.spread_under_feedback(width)?;
        self.close_under_feedback()
    }

    /// Straight down to the height `z` where the jaws last closed, at the blind descent's speed,
    /// stopping where the tips touch the pile.
    pub(super) fn back_down_to(&mut self, z: f64) -> Result<(), Halt> {
        let to = Pose { z, ..self.cmd };
        let sensor = self.p.sensor().clone();
        let speed = self.p.control().approach_speed_mm_s;
        let mut touch = |s: &Sample, _: f64| touches(s, &sensor);
        self.line_until(to, speed, &mut touch).map(|_| ())
    }

    /// Open the jaws to `width` at the close speed with Eqs. 1–5 running, then go on with the
    /// feedback for [`STRADDLE_SETTLE_S`] so that tips which slid off a bolt's crown come down
    /// onto the pile beside it.
    pub(super) fn spread_under_feedback(&mut self, width: f64) -> Result<(), Halt> {
        let speed = self.p.grasp().close_speed_mm_s;
        self.m.open_to(width, speed)?;
        let limit = jaw_wait_limit_s(width, speed);
        let t0 = self.now();
        let mut s = self.last;
        while self.m.jaws_busy() && self.now() - t0 < limit {
            s = self.feedback_step(&s, false)?;
        }
        let t1 = self.now();
        while self.now() - t1 < STRADDLE_SETTLE_S {
            s = self.feedback_step(&s, false)?;
        }
        Ok(())
    }
}

/// Feedback time after a straddle spread, s: Eq. 3 at its step limit lowers the hand 10 mm in
/// it (sim, M3 seed 11, 200 tasks: 0.2 and 0.5 s held alike, 40.7 and 41.6 % of attempts).
const STRADDLE_SETTLE_S: f64 = 0.2;

/// How a close and the check lift after it ended.
#[derive(Debug, Clone, Copy)]
pub(super) enum Drawn {
    /// d1 + d2 rose past the ride margin during the close.
    RodeOver,
    /// The fingertips met during the close.
    Shut,
    /// The jaws shut with unloaded sheets on the check lift; `close_z` is the hand height where
    /// the close ended.
    ShutOnLift { close_z: f64 },
    /// The tips are clear of the pile with something between them; check 1 read `after_close`.
    Clear { after_close: f64 },
}

/// How the close ended.
pub(super) enum Closed {
    /// d1 + d2 rose past the ride margin.
    RodeOver,
    /// The fingertips met.
    Shut,
    /// The jaws stopped on something (or the close timed out) with a gap between the tips.
    Gripping,
}

/// How the descent ended.
pub(super) enum Seated {
    NoContact,
    Timeout { one_finger: bool },
    Yes,
}

/// A fingertip touches something: both sheets together pressed more than four depression steps
/// past rest. Tilts are no sign of contact here: an empty fingertip rings by several tilt steps
/// (≈ 0.5°) after every stop of the hand.
fn touches(s: &Sample, sensor: &crate::profile::SensorSection) -> bool {
    s.d_sum() - 2.0 * sensor.depression_rest_mm > 4.0 * sensor.depression_step_mm + 1e-9
}
