//! The runner's moves: samples, dwells, straight lines and transits at the profile's speeds and
//! ramps, and opening the jaws.

use super::{Halt, Runner};
use crate::motion::{dwell, move_linear_until};
use crate::pipeline::geometry::clamp_to_workspace;
use crate::pose::Pose;
use crate::rig::{Gripper, SensorStream};
use crate::sensor::Sample;

/// What a still hold read of the sheets' d springs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Weighing {
    /// Mean of d1 + d2 over the hold, mm.
    pub mean_d_sum_mm: f64,
    /// A sheet read an end of the sensor's d range in the hold: the mean is not its stretch.
    pub d_saturated: bool,
}

impl Runner<'_> {
    /// The ramps of every move that may carry a bolt: the move-and-stop's own, so nothing held
    /// is shaken harder in transit than by the measured move itself.
    fn carrying_accel(&self) -> f64 {
        self.p.move_stop().accel_mm_s2
    }

    pub(super) fn tick(&mut self) -> Result<Sample, Halt> {
        self.last = self.m.next_sample()?;
        Ok(self.last)
    }

    pub(super) fn hold(&mut self, seconds: f64) -> Result<Sample, Halt> {
        self.hold_weighing(seconds).map(|(s, _)| s)
    }

    /// [`Self::hold`], also weighing what the sheets carry over the samples it read.
    pub(super) fn hold_weighing(&mut self, seconds: f64) -> Result<(Sample, Weighing), Halt> {
        let period = self.p.period_s();
        let mut last = None;
        let (mut sum, mut n, mut saturated) = (0.0, 0u32, false);
        dwell(&mut self.m, seconds, period, &mut |s| {
            last = Some(*s);
            sum += s.d_sum();
            n += 1;
            saturated |= s.d_saturated();
        })?;
        match last {
            Some(s) => self.last = s,
            None => {
                self.tick()?;
            }
        }
        let s = self.last;
        // A hold shorter than one sample weighs the sample after it.
        let weighing = Weighing {
            mean_d_sum_mm: if n > 0 { sum / f64::from(n) } else { s.d_sum() },
            d_saturated: if n > 0 { saturated } else { s.d_saturated() },
        };
        Ok((s, weighing))
    }

    /// A straight move at `speed_mm_s` (within the safety limit), every sample metered.
    pub(super) fn line(&mut self, to: Pose, speed_mm_s: f64) -> Result<(), Halt> {
        self.line_until(to, speed_mm_s, &mut |_: &Sample, _: f64| false)
            .map(|_| ())
    }

    /// [`Self::line`] that `stop(sample, jaw width)` may end early (braking at the move's
    /// acceleration); true when it did.
    pub(super) fn line_until(
        &mut self,
        to: Pose,
        speed_mm_s: f64,
        stop: &mut dyn FnMut(&Sample, f64) -> bool,
    ) -> Result<bool, Halt> {
        self.line_at(to, speed_mm_s, self.carrying_accel(), stop)
    }

    /// [`Self::line_until`] with its own ramps (within the safety limit).
    fn line_at(
        &mut self,
        to: Pose,
        speed_mm_s: f64,
        accel_mm_s2: f64,
        stop: &mut dyn FnMut(&Sample, f64) -> bool,
    ) -> Result<bool, Halt> {
        let to = clamp_to_workspace(self.p, to);
        if to.distance_mm(&self.cmd) < 1e-9 && to.angle_diff_deg(&self.cmd) < 1e-9 {
            return Ok(false);
        }
        let accel = accel_mm_s2.min(self.p.safety().max_accel_mm_s2);
        let speed = speed_mm_s.min(self.p.safety().max_speed_mm_s);
        let period = self.p.period_s();
        let mut last = None;
        let watch = &mut self.watch;
        let (end, stopped) = move_linear_until(
            &mut self.m,
            self.cmd,
            to,
            speed,
            accel,
            period,
            &mut |s, r| {
                last = Some(*s);
                if let Some(w) = watch.as_mut() {
                    w.see(s, r.pose());
                }
                stop(s, r.jaw_width())
            },
        )?;
        self.cmd = end;
        if let Some(s) = last {
            self.last = s;
        }
        Ok(stopped)
    }

    /// Up to the travel height, across, and down to `to`, at the travel speed, with the ramps of
    /// a move that may carry a bolt.
    pub(super) fn transit(&mut self, to: Pose) -> Result<(), Halt> {
        self.transit_at(to, self.carrying_accel())
    }

    /// [`Self::transit`] with open jaws that carry nothing: nothing can be shaken loose, so the
    /// ramps may be the profile's `empty_accel_mm_s2`.
    pub(super) fn transit_empty(&mut self, to: Pose) -> Result<(), Halt> {
        let accel = self
            .p
            .grasp()
            .empty_accel_mm_s2
            .unwrap_or(self.carrying_accel());
        self.transit_at(to, accel)
    }

    fn transit_at(&mut self, to: Pose, accel_mm_s2: f64) -> Result<(), Halt> {
        let v = self.p.grasp().travel_speed_mm_s;
        let travel = (self.p.rig().bin.center_mm[2] + self.p.control().approach_height_mm)
            .max(self.cmd.z)
            .max(to.z);
        let up = Pose {
            z: travel,
            ..self.cmd
        };
        let mut never = |_: &Sample, _: f64| false;
        self.line_at(up, v, accel_mm_s2, &mut never)?;
        self.line_at(Pose { z: travel, ..to }, v, accel_mm_s2, &mut never)?;
        self.line_at(to, v, accel_mm_s2, &mut never).map(|_| ())
    }

    pub(super) fn wait_jaws(&mut self, speed_mm_s: f64) -> Result<(), Halt> {
        let limit = jaw_wait_limit_s(self.p.grasp().open_width_mm, speed_mm_s);
        let t0 = self.now();
        self.tick()?;
        while self.m.jaws_busy() && self.now() - t0 < limit {
            self.tick()?;
        }
        Ok(())
    }

    /// Command the jaws to the opening width and go on while they move.
    pub(super) fn start_opening(&mut self) -> Result<(), Halt> {
        let g = self.p.grasp();
        self.m.open_to(g.open_width_mm, g.open_speed_mm_s)?;
        Ok(())
    }

    pub(super) fn open(&mut self) -> Result<(), Halt> {
        self.start_opening()?;
        self.wait_jaws(self.p.grasp().open_speed_mm_s)
    }
}

/// The longest a wait for the jaws to travel `width_mm` at `speed_mm_s` lasts, s: twice the
/// travel time and a second more, so jaws that stall end the wait instead of hanging the task.
pub(super) fn jaw_wait_limit_s(width_mm: f64, speed_mm_s: f64) -> f64 {
    width_mm / speed_mm_s * 2.0 + 1.0
}
