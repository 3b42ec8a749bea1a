//! Safety limits enforced on every rig (sim, COBOTTA, replay): [`Guarded`] wraps any [`Rig`] and
//!
//! - refuses a set-point outside the profile's workspace box (`safety.workspace_*_mm`);
//! - limits how far the forwarded set-point moves per sensor cycle: at most
//!   `safety.max_speed_mm_s` and speeding up by at most `safety.max_accel_mm_s2` (slowing down is
//!   always allowed — stopping is the safe direction). A far set-point is approached at the limit,
//!   never jumped to. A step's size is [`Pose::step_mm`], the metric motion uses too;
//! - runs a sensor watchdog on sample time: while the arm moves, a gap of more than
//!   `safety.watchdog_ms` between fresh samples (or a repeated sample) halts the arm, and the
//!   error stays latched until the next [`Rig::begin_task`] (or [`Rig::clear_fault`], to retract);
//! - halts the arm at the next call of any kind once its [`HaltFlag`] is requested (halt now,
//!   from any thread), answering that call with [`RigError::Halted`].
//!
//! Pure logic: time comes only from the samples, so it is deterministic on the simulated rig.

use crate::halt::{HaltFlag, HaltWatch};
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Arm, GraspPose, Gripper, Rig, RigError, SensorStream};
use crate::sensor::Sample;

/// The limits, copied out of a profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub workspace_min_mm: [f64; 3],
    pub workspace_max_mm: [f64; 3],
    pub max_speed_mm_s: f64,
    pub max_accel_mm_s2: f64,
    pub watchdog_ms: f64,
    pub period_s: f64,
}

impl Limits {
    pub fn from_profile(p: &Profile) -> Limits {
        let s = p.safety();
        Limits {
            workspace_min_mm: s.workspace_min_mm,
            workspace_max_mm: s.workspace_max_mm,
            max_speed_mm_s: s.max_speed_mm_s,
            max_accel_mm_s2: s.max_accel_mm_s2,
            watchdog_ms: s.watchdog_ms,
            period_s: p.period_s(),
        }
    }

    pub fn check_target(&self, p: &Pose) -> Result<(), RigError> {
        let finite = [p.rx, p.ry, p.rz].iter().all(|a| a.is_finite());
        if finite && p.within(&self.workspace_min_mm, &self.workspace_max_mm) {
            Ok(())
        } else {
            Err(RigError::Refused(format!(
                "set-point {p} is outside the workspace box {:?}..{:?} mm",
                self.workspace_min_mm, self.workspace_max_mm
            )))
        }
    }
}

/// The per-cycle tracker: where the forwarded set-point goes next. Pure.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracker {
    /// Forwarded set-point at the last sample.
    pub base: Pose,
    /// Speed of the forwarded set-point over the last cycle, mm/s (step metric).
    pub speed: f64,
}

impl Tracker {
    pub fn new(at: Pose) -> Tracker {
        Tracker {
            base: at,
            speed: 0.0,
        }
    }

    /// The set-point to forward for the coming cycle toward `target`, and whether it was limited.
    pub fn step(&self, target: &Pose, lim: &Limits) -> (Pose, bool) {
        let d = self.base.step_mm(target);
        let v = lim
            .max_speed_mm_s
            .min(self.speed + lim.max_accel_mm_s2 * lim.period_s);
        let max_step = v * lim.period_s;
        if d <= max_step + 1e-12 {
            (*target, false)
        } else {
            (self.base.lerp(target, max_step / d), true)
        }
    }

    /// A cycle passed with `forwarded` commanded.
    pub fn commit(&mut self, forwarded: Pose, period_s: f64) {
        self.speed = self.base.step_mm(&forwarded) / period_s;
        self.base = forwarded;
    }
}

/// Counters of what the guard did, for records and the TUI.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct GuardStats {
    pub refused: u64,
    pub limited_cycles: u64,
    pub watchdog_halts: u64,
    pub error_halts: u64,
}

/// A rig with the profile's safety limits enforced. See the module docs.
pub struct Guarded<R: Rig> {
    inner: R,
    lim: Limits,
    tracker: Option<Tracker>,
    target: Option<Pose>,
    forwarded: Option<Pose>,
    servoed_this_cycle: bool,
    last: Option<(u64, f64)>,
    fault: Option<RigError>,
    /// Its own halt flag's watch first, then those of [`Rig::watch_halt`].
    halt: Vec<HaltWatch>,
    pub stats: GuardStats,
}

impl<R: Rig> Guarded<R> {
    pub fn new(inner: R, profile: &Profile) -> Guarded<R> {
        Guarded::with_limits(inner, Limits::from_profile(profile))
    }

    pub fn with_limits(mut inner: R, lim: Limits) -> Guarded<R> {
        let halt = HaltFlag::new();
        inner.watch_halt(&halt);
        Guarded {
            inner,
            lim,
            tracker: None,
            target: None,
            forwarded: None,
            servoed_this_cycle: false,
            last: None,
            fault: None,
            halt: vec![halt.watch()],
            stats: GuardStats::default(),
        }
    }

    /// The flag whose request halts this rig now (hand it to a key handler on another thread).
    pub fn halt_flag(&self) -> HaltFlag {
        self.halt[0].flag().clone()
    }

    /// A latched fault, or a halt request not yet acted on (which halts the arm now).
    fn blocked(&mut self) -> Result<(), RigError> {
        // Every watch is taken, so one request is answered once.
        let halted = self.halt.iter_mut().fold(false, |any, w| w.take() | any);
        if halted {
            self.resync();
            if let Err(e) = self.inner.halt() {
                tracing::error!("halt now failed: {e}");
            }
            tracing::warn!("safety: halted by the operator");
            return Err(RigError::Halted);
        }
        match &self.fault {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    pub fn inner(&self) -> &R {
        &self.inner
    }
    pub fn inner_mut(&mut self) -> &mut R {
        &mut self.inner
    }

    fn resync(&mut self) {
        self.tracker = None;
        self.target = None;
        self.forwarded = None;
        self.servoed_this_cycle = false;
    }

    /// Is the arm (its forwarded set-point) moving?
    fn moving(&self) -> bool {
        match (&self.tracker, &self.target, &self.forwarded) {
            (Some(t), Some(target), Some(fwd)) => {
                t.speed > 1e-9 || fwd.step_mm(target) > 1e-9 || t.base.step_mm(fwd) > 1e-9
            }
            _ => false,
        }
    }

    fn forward(&mut self) -> Result<(), RigError> {
        let (Some(tracker), Some(target)) = (&self.tracker, &self.target) else {
            return Ok(());
        };
        let (next, limited) = tracker.step(target, &self.lim);
        if limited {
            self.stats.limited_cycles += 1;
        }
        self.forwarded = Some(next);
        match self.inner.servo(next) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.trip(e, false)),
        }
    }

    /// Halt the inner rig after an error; latch and return the error.
    fn trip(&mut self, e: RigError, watchdog: bool) -> RigError {
        if watchdog {
            self.stats.watchdog_halts += 1;
        } else {
            self.stats.error_halts += 1;
        }
        if let Err(h) = self.inner.halt() {
            tracing::error!("halt after \"{e}\" failed too: {h}");
        }
        tracing::warn!("safety: {e}; arm halted");
        self.resync();
        self.fault = Some(e.clone());
        e
    }
}

impl<R: Rig> SensorStream for Guarded<R> {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.blocked()?;
        // No new set-point this cycle: keep tracking the last one.
        if !self.servoed_this_cycle && self.tracker.is_some() {
            self.forward()?;
        }
        let moving = self.moving();
        let s = match self.inner.next_sample() {
            Ok(s) => s,
            Err(e) if moving => return Err(self.trip(e, false)),
            Err(e) => return Err(e),
        };
        if let Some((seq, t)) = self.last {
            let gap_ms = (s.t - t) * 1e3;
            let stale = s.seq <= seq || s.t.partial_cmp(&t) != Some(std::cmp::Ordering::Greater);
            if moving && (stale || gap_ms > self.lim.watchdog_ms) {
                return Err(self.trip(RigError::Watchdog(gap_ms.max(0.0)), true));
            }
        }
        self.last = Some((s.seq, s.t));
        if let (Some(tr), Some(fwd)) = (&mut self.tracker, self.forwarded) {
            tr.commit(fwd, self.lim.period_s);
        }
        self.servoed_this_cycle = false;
        Ok(s)
    }

    crate::forward_rig!(self.inner => link_health);
}

impl<R: Rig> Arm for Guarded<R> {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.blocked()?;
        if let Err(e) = self.lim.check_target(&target) {
            self.stats.refused += 1;
            return Err(e);
        }
        if self.tracker.is_none() {
            let at = self.inner.pose();
            self.tracker = Some(Tracker::new(at));
            self.forwarded = Some(at);
        }
        self.target = Some(target);
        self.servoed_this_cycle = true;
        self.forward()
    }

    fn halt(&mut self) -> Result<(), RigError> {
        self.resync();
        self.inner.halt()
    }

    crate::forward_rig!(self.inner => pose);
}

impl<R: Rig> Gripper for Guarded<R> {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.blocked()?;
        self.inner.open_to(width_mm, speed_mm_s)
    }
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.blocked()?;
        self.inner.grip(force_n, speed_mm_s)
    }
    crate::forward_rig!(self.inner => jaw_width, jaws_busy);
}

impl<R: Rig> Rig for Guarded<R> {
    fn clear_fault(&mut self) {
        self.fault = None;
        self.resync();
        self.last = None;
        self.inner.clear_fault();
    }
    /// Requests of `flag` halt this rig too (besides its own, [`Guarded::halt_flag`]).
    fn watch_halt(&mut self, flag: &HaltFlag) {
        self.halt.push(flag.watch());
        self.inner.watch_halt(flag);
    }
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.fault = None;
        self.resync();
        self.last = None;
        self.inner.begin_task(task_seed)
    }
    fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        self.resync();
        self.inner.stage_grasp(count, pose)
    }
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.resync();
        self.inner.shutdown()
    }
    crate::forward_rig!(self.inner => describe, ground_truth, between_tips);
}

#[cfg(test)]
mod tests;
