//! Safety limits enforced on every rig (sim, COBOTTA, replay): [`Guarded`] wraps any [`Rig`] and
//!
//! - refuses a set-point outside the profile's workspace box (`safety.workspace_*_mm`);
//! - limits how far the forwarded set-point moves per sensor cycle: at most
//!   `safety.max_speed_mm_s` and speeding up by at most `safety.max_accel_mm_s2` (slowing down is
//!   always allowed — stopping is the safe direction). A far set-point is approached at the limit,
//!   never jumped to. A step's size is [`Pose::step_mm`], the metric motion uses too;
//! - runs a sensor watchdog on sample time: while the arm moves, a gap of more than
//!   `safety.watchdog_ms` between fresh samples (or a repeated sample) halts the arm, and the
//!   error stays latched until the next [`Rig::begin_task`].
//!
//! Pure logic: time comes only from the samples, so it is deterministic on the simulated rig.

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

    /// Is a position inside the workspace box?
    fn inside(&self, p: &Pose) -> bool {
        let v = [p.x, p.y, p.z];
        (0..3).all(|i| {
            v[i].is_finite() && v[i] >= self.workspace_min_mm[i] && v[i] <= self.workspace_max_mm[i]
        })
    }

    pub fn check_target(&self, p: &Pose) -> Result<(), RigError> {
        let finite = [p.rx, p.ry, p.rz].iter().all(|a| a.is_finite());
        if finite && self.inside(p) {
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
    pub stats: GuardStats,
}

impl<R: Rig> Guarded<R> {
    pub fn new(inner: R, profile: &Profile) -> Guarded<R> {
        Guarded::with_limits(inner, Limits::from_profile(profile))
    }

    pub fn with_limits(inner: R, lim: Limits) -> Guarded<R> {
        Guarded {
            inner,
            lim,
            tracker: None,
            target: None,
            forwarded: None,
            servoed_this_cycle: false,
            last: None,
            fault: None,
            stats: GuardStats::default(),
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
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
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
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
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
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        self.inner.open_to(width_mm, speed_mm_s)
    }
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if let Some(e) = &self.fault {
            return Err(e.clone());
        }
        self.inner.grip(force_n, speed_mm_s)
    }
    crate::forward_rig!(self.inner => jaw_width, jaws_busy);
}

impl<R: Rig> Rig for Guarded<R> {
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
    crate::forward_rig!(self.inner => describe, ground_truth);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::move_linear;

    /// An arm that jumps to each set-point; samples every 5 ms unless told otherwise.
    struct TestRig {
        pose: Pose,
        commanded: Vec<Pose>,
        seq: u64,
        t: f64,
        /// Extra delay before the sample with this sequence number, s.
        late: Option<(u64, f64)>,
        /// Repeat the previous sample instead of producing this one.
        repeat: Option<u64>,
        fail: Option<u64>,
        halts: u32,
    }

    impl TestRig {
        fn new() -> TestRig {
            TestRig {
                pose: Pose::at(200.0, 0.0, 100.0),
                commanded: Vec::new(),
                seq: 0,
                t: 0.0,
                late: None,
                repeat: None,
                fail: None,
                halts: 0,
            }
        }
    }

    impl SensorStream for TestRig {
        fn next_sample(&mut self) -> Result<Sample, RigError> {
            if self.fail == Some(self.seq) {
                return Err(RigError::Sensor("link died".into()));
            }
            if self.repeat == Some(self.seq) {
                self.repeat = None;
                return Ok(Sample {
                    seq: self.seq - 1,
                    t: self.t,
                    ..Sample::default()
                });
            }
            self.t += 0.005;
            if let Some((seq, extra)) = self.late
                && seq == self.seq
            {
                self.t += extra;
            }
            let s = Sample {
                seq: self.seq,
                t: self.t,
                ..Sample::default()
            };
            self.seq += 1;
            Ok(s)
        }
    }
    impl Arm for TestRig {
        fn servo(&mut self, target: Pose) -> Result<(), RigError> {
            self.pose = target;
            self.commanded.push(target);
            Ok(())
        }
        fn pose(&self) -> Pose {
            self.pose
        }
        fn halt(&mut self) -> Result<(), RigError> {
            self.halts += 1;
            Ok(())
        }
    }
    impl Gripper for TestRig {
        fn open_to(&mut self, _: f64, _: f64) -> Result<(), RigError> {
            Ok(())
        }
        fn grip(&mut self, _: f64, _: f64) -> Result<(), RigError> {
            Ok(())
        }
        fn jaw_width(&self) -> f64 {
            0.0
        }
        fn jaws_busy(&self) -> bool {
            false
        }
    }
    impl Rig for TestRig {
        fn describe(&self) -> String {
            "test".into()
        }
    }

    fn limits() -> Limits {
        Limits {
            workspace_min_mm: [100.0, -100.0, 0.0],
            workspace_max_mm: [300.0, 100.0, 200.0],
            max_speed_mm_s: 300.0,
            max_accel_mm_s2: 5000.0,
            watchdog_ms: 20.0,
            period_s: 0.005,
        }
    }

    #[test]
    fn set_points_outside_the_box_are_refused_and_never_forwarded() {
        let mut g = Guarded::with_limits(TestRig::new(), limits());
        for bad in [
            Pose::at(99.0, 0.0, 100.0),
            Pose::at(200.0, 100.5, 100.0),
            Pose::at(200.0, 0.0, -1.0),
            Pose::at(f64::NAN, 0.0, 100.0),
            Pose {
                rz: f64::INFINITY,
                ..Pose::at(200.0, 0.0, 100.0)
            },
        ] {
            let e = g.servo(bad).unwrap_err();
            assert!(matches!(e, RigError::Refused(_)), "{e}");
        }
        assert_eq!(g.stats.refused, 5);
        assert!(g.inner().commanded.is_empty());
        // The box edge itself is inside.
        g.servo(Pose::at(200.0, 100.0, 100.0)).unwrap();
    }

    #[test]
    fn a_far_set_point_is_approached_within_speed_and_acceleration() {
        let lim = limits();
        let mut g = Guarded::with_limits(TestRig::new(), lim.clone());
        let start = g.pose();
        let target = start.translated_local(50.0, 0.0, 0.0);
        g.servo(target).unwrap();
        for _ in 0..200 {
            g.next_sample().unwrap();
        }
        let c = &g.inner().commanded;
        let mut prev = start;
        let mut prev_v = 0.0;
        for p in c {
            let v = prev.step_mm(p) / lim.period_s;
            assert!(v <= lim.max_speed_mm_s + 1e-6, "{v}");
            assert!(v - prev_v <= lim.max_accel_mm_s2 * lim.period_s + 1e-6);
            prev = *p;
            prev_v = v;
        }
        assert_eq!(*c.last().unwrap(), target);
        // 50 mm: 60 ms ramp to 300 mm/s (9 mm), then cruise — about 36 cycles, not 1.
        let cycles = c.iter().position(|p| *p == target).unwrap();
        assert!((30..45).contains(&cycles), "{cycles}");
        assert!(g.stats.limited_cycles > 25);
    }

    #[test]
    fn the_move_and_stop_trajectory_passes_unchanged() {
        // 240 mm/s, 2400 mm/s² is inside 300 mm/s, 5000 mm/s²: the guard must not distort it.
        let mut g = Guarded::with_limits(TestRig::new(), limits());
        let from = g.pose();
        let to = from.translated_local(-100.0, 0.0, 0.0);
        move_linear(&mut g, from, to, 240.0, 2400.0, 0.005, &mut |_| {}).unwrap();
        assert_eq!(g.stats.limited_cycles, 0);
        assert_eq!(*g.inner().commanded.last().unwrap(), to);
    }

    #[test]
    fn a_late_sample_while_moving_halts_and_latches() {
        let mut r = TestRig::new();
        r.late = Some((10, 0.021));
        let mut g = Guarded::with_limits(r, limits());
        let from = g.pose();
        let e = move_linear(
            &mut g,
            from,
            from.translated_local(30.0, 0.0, 0.0),
            100.0,
            1000.0,
            0.005,
            &mut |_| {},
        )
        .unwrap_err();
        assert!(
            matches!(e, RigError::Watchdog(ms) if (ms - 26.0).abs() < 1e-6),
            "{e}"
        );
        assert_eq!(g.inner().halts, 1);
        assert_eq!(g.stats.watchdog_halts, 1);
        // Latched: nothing moves until the next task, and every call says why.
        assert_eq!(g.servo(from), Err(e.clone()));
        assert_eq!(g.next_sample().map(|s| s.seq), Err(e.clone()));
        assert_eq!(g.open_to(10.0, 10.0), Err(e));
        g.begin_task(2).unwrap();
        g.servo(from).unwrap();
        g.next_sample().unwrap();
    }

    #[test]
    fn a_late_sample_while_still_is_fine() {
        let mut r = TestRig::new();
        r.late = Some((3, 0.5));
        let mut g = Guarded::with_limits(r, limits());
        let here = g.pose();
        g.servo(here).unwrap();
        for _ in 0..6 {
            g.next_sample().unwrap();
        }
        assert_eq!(g.inner().halts, 0);
    }

    #[test]
    fn a_repeated_sample_while_moving_is_not_fresh() {
        let mut r = TestRig::new();
        r.repeat = Some(5);
        let mut g = Guarded::with_limits(r, limits());
        let target = g.pose().translated_local(0.0, 20.0, 0.0);
        g.servo(target).unwrap();
        let mut err = None;
        for _ in 0..10 {
            if let Err(e) = g.next_sample() {
                err = Some(e);
                break;
            }
        }
        // The repeat carries the previous sample's time: a gap of 0 ms, stale all the same.
        assert_eq!(err, Some(RigError::Watchdog(0.0)));
        assert_eq!(g.inner().halts, 1);
    }

    #[test]
    fn a_sensor_error_while_moving_halts() {
        let mut r = TestRig::new();
        r.fail = Some(4);
        let mut g = Guarded::with_limits(r, limits());
        let target = g.pose().translated_local(0.0, 20.0, 0.0);
        g.servo(target).unwrap();
        let e = (0..10).find_map(|_| g.next_sample().err()).unwrap();
        assert_eq!(e, RigError::Sensor("link died".into()));
        assert_eq!((g.inner().halts, g.stats.error_halts), (1, 1));
    }
}
