//! The state machine itself. Every rig call goes through [`Meter`] (rig time, live sample events,
//! budget and stop).

use super::geometry::{
    clamp_to_bin, clamp_to_workspace, inside_bin, move_stop_start, over_bin, random_start,
};
use super::meter::Meter;
use super::{
    Attempt, AttemptOutcome, CLOSE_TRACE_EVERY, CLOSE_TRACE_MAX, Event, Phase, PhaseTimes,
    PipelineError, RetryReason, TaskEnd, TaskOutcome,
};
use crate::control::{Convergence, Correction, Seating, feedback};
use crate::counting::CountEstimator;
use crate::grasp::{GraspChecks, l2_norm};
use crate::motion::{dwell, move_linear_until};
use crate::movestop::move_and_stop;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use crate::rng::Rng;
use crate::sensor::Sample;
use std::sync::atomic::AtomicBool;

/// Stream index of the pipeline's own random numbers (start points) under the task seed, so they
/// never coincide with the rig's noise stream seeded from the same task seed.
const PIPELINE_STREAM: u64 = 0x5049_434B; // "PICK"
/// Wait after a move or a jaw stop before a grasp check reads the sensors: the stop's transient.
const SETTLE_S: f64 = 0.1;
/// Wait after opening over a bin so released bolts have landed before the hand moves on.
const RELEASE_S: f64 = 0.4;
/// Fingertip gap at which the jaws count as shut on nothing, mm (well under any bolt's width).
const SHUT_WIDTH_MM: f64 = 0.5;
/// |t1| above which a fingertip is side-loaded (squeezing something) during the close.
const GRIP_TILT_DEG: f64 = 0.5;
/// Clearance of the fingertips above the output bin's rim when opening.
const PLACE_CLEARANCE_MM: f64 = 5.0;

/// Run one task from `rig.begin_task(task_seed)` to a placement or a give-up.
///
/// `stop` is polled every sample (the campaign's Ctrl-C / TUI stop); `on_event` sees every state
/// change and every [`super::SAMPLE_EVENT_EVERY`]th sample. A refused command or a simulation
/// failure ends the task as [`TaskEnd::RigFault`]; other rig errors are returned.
pub fn run_task(
    rig: &mut dyn Rig,
    profile: &Profile,
    estimator: Option<&dyn CountEstimator>,
    task_seed: u64,
    stop: &AtomicBool,
    on_event: &mut (dyn FnMut(&Event) + Send),
) -> Result<TaskOutcome, PipelineError> {
    let estimator = match (profile.campaign().estimation, estimator) {
        (true, None) => return Err(PipelineError::NoEstimator),
        (true, e) => e,
        (false, _) => None,
    };
    rig.begin_task(task_seed)?;
    let truth0 = rig.ground_truth();
    on_event(&Event::TaskStarted { seed: task_seed });
    let mut run = Runner {
        m: Meter {
            inner: rig,
            stop,
            on_event,
            t_first: None,
            t_last: 0.0,
            samples: 0,
            period: profile.period_s(),
            budget_s: profile.campaign().task_budget_s,
            over_budget: false,
            stop_seen: false,
        },
        p: profile,
        est: estimator,
        rng: Rng::new(Rng::derive(task_seed, PIPELINE_STREAM)),
        attempts: Vec::new(),
        times: PhaseTimes::default(),
        phase: None,
        phase_start: 0.0,
        attempt: 0,
        cmd: Pose::default(),
        last: Sample::default(),
        reseat: false,
        watch: None,
        top_contact_z: None,
    };
    let end = match run.run() {
        Ok(end) => end,
        Err(Halt::Rig(RigError::Stopped)) if run.m.over_budget => TaskEnd::BudgetExceeded,
        Err(Halt::Rig(RigError::Stopped)) if run.m.stop_seen => {
            let _ = run.m.inner.halt();
            return Err(PipelineError::Stopped);
        }
        Err(Halt::Rig(e @ (RigError::Refused(_) | RigError::Sim(_)))) => {
            let _ = run.m.inner.halt();
            TaskEnd::RigFault(e.to_string())
        }
        Err(Halt::Rig(e)) => return Err(e.into()),
        Err(Halt::Estimator(e)) => return Err(PipelineError::Estimator(e)),
    };
    run.close_phase();
    let time_s = run.m.elapsed();
    let placed_true = match (truth0, run.m.inner.ground_truth()) {
        (Some(a), Some(b)) => Some(b.in_output_bin.saturating_sub(a.in_output_bin)),
        _ => None,
    };
    let health = run.m.inner.link_health();
    let link = (health.frames_ok > 0).then_some(health);
    (run.m.on_event)(&Event::TaskFinished {
        end: end.clone(),
        time_s,
    });
    Ok(TaskOutcome {
        seed: task_seed,
        end,
        time_s,
        phase_times: run.times,
        attempts: run.attempts,
        placed_true,
        link,
    })
}

/// Why the state machine left early.
enum Halt {
    Rig(RigError),
    Estimator(String),
}

impl From<RigError> for Halt {
    fn from(e: RigError) -> Halt {
        Halt::Rig(e)
    }
}

/// How an attempt ended.
enum AttemptEnd {
    Placed,
    Retry(RetryReason),
}

struct Runner<'a> {
    m: Meter<'a>,
    p: &'a Profile,
    est: Option<&'a dyn CountEstimator>,
    rng: Rng,
    attempts: Vec<Attempt>,
    times: PhaseTimes,
    phase: Option<Phase>,
    phase_start: f64,
    attempt: u32,
    /// The newest set-point; corrections accumulate on it, not on the lagging measured pose.
    cmd: Pose,
    last: Sample,
    /// The next attempt seats again where the hand is (after a ride-over).
    reseat: bool,
    /// Watches the grip on every metered move while set (the transport).
    watch: Option<GripWatch>,
    /// Highest hand z at a first contact so far in this task: the pile's top, as far as known.
    top_contact_z: Option<f64>,
}

/// Where a grip went empty for good: the hand pose at the first sample from which Eq. 6 stayed
/// at or under the threshold.
struct GripWatch {
    threshold: f64,
    emptied_at: Option<Pose>,
}

impl GripWatch {
    fn see(&mut self, s: &Sample, hand: Pose) {
        if l2_norm(s) > self.threshold {
            self.emptied_at = None;
        } else if self.emptied_at.is_none() {
            self.emptied_at = Some(hand);
        }
    }
}

impl Runner<'_> {
    fn run(&mut self) -> Result<TaskEnd, Halt> {
        self.cmd = self.m.inner.pose();
        for attempt in 1..=self.p.campaign().max_attempts {
            self.attempt = attempt;
            match self.attempt_once()? {
                AttemptEnd::Placed => {
                    self.m.emit(Event::Placed { attempt });
                    return Ok(TaskEnd::Placed);
                }
                AttemptEnd::Retry(reason) => {
                    if let Some(a) = self.attempts.last_mut() {
                        a.retry = Some(reason);
                    }
                    self.m.emit(Event::Retry { attempt, reason });
                }
            }
        }
        Ok(TaskEnd::AttemptsExhausted)
    }

    fn current(&mut self) -> &mut Attempt {
        self.attempts.last_mut().expect("an attempt is running")
    }

    fn now(&self) -> f64 {
        self.m.elapsed()
    }

    fn close_phase(&mut self) {
        if let Some(p) = self.phase {
            *self.times.slot(p) += self.now() - self.phase_start;
        }
    }

    fn enter(&mut self, phase: Phase) {
        self.close_phase();
        self.phase = Some(phase);
        self.phase_start = self.now();
        let (attempt, t) = (self.attempt, self.phase_start);
        self.m.emit(Event::PhaseEntered { attempt, phase, t });
    }

    fn tick(&mut self) -> Result<Sample, Halt> {
        self.last = self.m.next_sample()?;
        Ok(self.last)
    }

    fn hold(&mut self, seconds: f64) -> Result<Sample, Halt> {
        let period = self.p.period_s();
        let mut last = None;
        dwell(&mut self.m, seconds, period, &mut |s| last = Some(*s))?;
        match last {
            Some(s) => self.last = s,
            None => {
                self.tick()?;
            }
        }
        Ok(self.last)
    }

    /// A straight move at `speed_mm_s` (within the safety limit), every sample metered.
    fn line(&mut self, to: Pose, speed_mm_s: f64) -> Result<(), Halt> {
        self.line_until(to, speed_mm_s, &mut |_: &Sample, _: f64| false)
            .map(|_| ())
    }

    /// [`Self::line`] that `stop(sample, jaw width)` may end early (braking at the move's
    /// acceleration); true when it did.
    fn line_until(
        &mut self,
        to: Pose,
        speed_mm_s: f64,
        stop: &mut dyn FnMut(&Sample, f64) -> bool,
    ) -> Result<bool, Halt> {
        let to = clamp_to_workspace(self.p, to);
        if to.distance_mm(&self.cmd) < 1e-9 && to.angle_diff_deg(&self.cmd) < 1e-9 {
            return Ok(false);
        }
        // Transport shares the excitation's gentle ramps: nothing held is shaken harder in transit
        // than by the measured move itself.
        let accel = self
            .p
            .move_stop()
            .accel_mm_s2
            .min(self.p.safety().max_accel_mm_s2);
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

    /// Up to the travel height, across, and down to `to`, at the travel speed.
    fn transit(&mut self, to: Pose) -> Result<(), Halt> {
        let v = self.p.grasp().travel_speed_mm_s;
        let travel = (self.p.rig().bin.center_mm[2] + self.p.control().approach_height_mm)
            .max(self.cmd.z)
            .max(to.z);
        let up = Pose {
            z: travel,
            ..self.cmd
        };
        self.line(up, v)?;
        self.line(Pose { z: travel, ..to }, v)?;
        self.line(to, v)
    }

    fn wait_jaws(&mut self, speed_mm_s: f64) -> Result<(), Halt> {
        let limit = self.p.grasp().open_width_mm / speed_mm_s * 2.0 + 1.0;
        let t0 = self.now();
        self.tick()?;
        while self.m.jaws_busy() && self.now() - t0 < limit {
            self.tick()?;
        }
        Ok(())
    }

    fn open(&mut self) -> Result<(), Halt> {
        let g = self.p.grasp();
        let (w, v) = (g.open_width_mm, g.open_speed_mm_s);
        self.m.open_to(w, v)?;
        self.wait_jaws(v)
    }

    fn attempt_once(&mut self) -> Result<AttemptEnd, Halt> {
        // After a ride-over the tips are still in the pile: seat again where they are.
        let reseat = std::mem::take(&mut self.reseat);
        let start = if reseat {
            self.cmd
        } else {
            let mut start = random_start(self.p, &mut self.rng);
            if let (Some(c), Some(top)) = (self.p.control().retry_clearance_mm, self.top_contact_z)
            {
                // The pile's top is known now: no need to feel for it from the approach height.
                start.z = start.z.min(top + c);
            }
            start
        };
        self.attempts.push(Attempt {
            start_xy: [start.x, start.y],
            contact_s: None,
            converged: false,
            checks: None,
            grasped: false,
            estimate: None,
            true_held: None,
            retry: None,
            outcome: None,
            held_after_lift: None,
            close_sum_mm: Vec::new(),
            remeasure: None,
            emptied_at_xy: None,
        });
        let attempt = self.attempt;
        self.m.emit(Event::AttemptStarted { attempt, start });

        self.enter(Phase::Approach);
        let g = self.p.grasp().clone();
        self.m.open_to(g.open_width_mm, g.open_speed_mm_s)?;
        if !reseat {
            self.transit(start)?;
        }
        self.wait_jaws(g.open_speed_mm_s)?;

        match self.descend()? {
            Seated::NoContact => {
                return self.end(AttemptOutcome::NoContact, RetryReason::NoContact);
            }
            Seated::Timeout { one_finger } => {
                let o = if one_finger {
                    AttemptOutcome::OneFinger
                } else {
                    AttemptOutcome::FeedbackTimeout
                };
                return self.end(o, RetryReason::FeedbackTimeout);
            }
            Seated::Yes => {}
        }

        self.enter(Phase::Close);
        match self.close_under_feedback()? {
            Closed::RodeOver => {
                self.m.open_to(g.open_width_mm, g.open_speed_mm_s)?;
                self.wait_jaws(g.open_speed_mm_s)?;
                self.reseat = !reseat;
                return self.end(AttemptOutcome::RodeOver, RetryReason::RodeOver);
            }
            Closed::Shut => {
                // The fingertips met: nothing can be between them, so there is nothing to lift
                // or check. Reopen and start over elsewhere.
                self.m.open_to(g.open_width_mm, g.open_speed_mm_s)?;
                return self.end(AttemptOutcome::ClosedOnAir, RetryReason::NotGrasped);
            }
            Closed::Gripping => {}
        }

        // Check 1 once the tips are just clear of the pile: pressed on it, friction alone
        // deflects the sheets past any threshold a held bolt reaches.
        self.enter(Phase::Lift);
        let clear = Pose {
            z: self.cmd.z + g.check_lift_mm,
            ..self.cmd
        };
        // The force-mode jaws keep closing on a squeeze that fades, so jaws shut with unloaded
        // sheets on the way up mean the squeeze was the pile's, not a bolt's.
        let threshold = g.l2_threshold;
        let tips_met = self.line_until(clear, g.check_lift_speed_mm_s, &mut |s, width| {
            width <= SHUT_WIDTH_MM && l2_norm(s) <= threshold
        })?;
        let after_close = self.check(1)?;
        if tips_met && after_close <= threshold {
            // Nothing between the tips: no further lift, no check 2.
            self.current().held_after_lift = self.m.ground_truth().map(|t| t.held);
            self.m.open_to(g.open_width_mm, g.open_speed_mm_s)?;
            return self.end(AttemptOutcome::ClosedOnAir, RetryReason::NotGrasped);
        }
        let lifted = Pose {
            z: self.cmd.z + (g.lift_mm - g.check_lift_mm),
            ..self.cmd
        };
        // Not at the travel speed: in the sim a bolt held by the tip edges is shaken loose more
        // often on a 200 mm/s lift than on an 80 mm/s one.
        self.line(lifted, g.lift_speed_mm_s)?;
        // Check 2 at the top of the lift, where the move-and-stop would begin: a grasp already
        // lost is dropped back here instead of being carried to the move-and-stop start.
        let checks = GraspChecks {
            after_close,
            before_move: self.check(2)?,
            after_move_stop: None,
            before_place: None,
        };
        let grasped = checks.decide(g.rule, g.l2_threshold);
        let held_after_lift = self.m.ground_truth().map(|t| t.held);
        let outcome = if checks.before_move > g.l2_threshold {
            AttemptOutcome::Held
        } else if checks.after_close > g.l2_threshold {
            AttemptOutcome::SqueezedThenLost
        } else {
            AttemptOutcome::ClosedOnAir
        };
        let a = self.current();
        a.checks = Some(checks);
        a.grasped = grasped;
        a.held_after_lift = held_after_lift;
        a.outcome = Some(outcome);
        if !grasped {
            self.drop_back(false)?;
            return self.end(outcome, RetryReason::NotGrasped);
        }

        if let Some(est) = self.est {
            self.enter(Phase::MoveStop);
            let z = self.cmd.z;
            self.transit(move_stop_start(self.p, z))?;
            self.hold(SETTLE_S)?;
            let start = self.cmd;
            let (trace, mut true_held) = self.move_and_stop()?;
            let (first, decisions) = est.decide(&trace).map_err(Halt::Estimator)?;
            self.m.emit(Event::MoveStopTrace {
                attempt: self.attempt,
                trace,
                true_held,
                remeasure: false,
            });
            let mut estimate = first;
            let unsure = match (self.p.estimator().remeasure_margin(), &decisions) {
                (Some(m), Some(d)) => crate::counting::is_unsure(&first, d, m),
                _ => false,
            };
            if unsure {
                // Once more from where the first move began, then decide on both.
                let t0 = self.now();
                self.line(start, self.p.move_stop().speed_mm_s)?;
                self.hold(SETTLE_S)?;
                let (trace, held) = self.move_and_stop()?;
                true_held = held;
                let (second, again) = est.decide(&trace).map_err(Halt::Estimator)?;
                self.m.emit(Event::MoveStopTrace {
                    attempt: self.attempt,
                    trace,
                    true_held,
                    remeasure: true,
                });
                if let (Some(a), Some(b)) = (&decisions, &again) {
                    estimate = crate::counting::combine(a, b);
                }
                let time_s = self.now() - t0;
                self.current().remeasure = Some(crate::counting::Remeasure {
                    first,
                    second,
                    time_s,
                });
            }
            // Eq. 6 once more, on the still hand: whatever the spectrum says, an empty grip
            // holds nothing.
            let after_move_stop = self.check(3)?;
            let a = self.current();
            a.estimate = Some(estimate);
            a.true_held = true_held;
            if let Some(c) = a.checks.as_mut() {
                c.after_move_stop = Some(after_move_stop);
            }
            self.m.emit(Event::Estimate { estimate });
            if after_move_stop <= g.l2_threshold {
                self.drop_back(false)?;
                return self.end(outcome, RetryReason::LostInMoveStop);
            }
            if estimate.count != 1 {
                self.drop_back(true)?;
                return self.end(outcome, RetryReason::CountNotOne);
            }
        }

        self.enter(Phase::Transport);
        let out = &self.p.rig().output_bin;
        let z = out.center_mm[2] + out.size_mm[2] + PLACE_CLEARANCE_MM;
        let over = over_bin(out, z);
        self.watch = Some(GripWatch {
            threshold: g.l2_threshold,
            emptied_at: None,
        });
        self.transit(over)?;
        let watch = self.watch.take();
        self.enter(Phase::Place);
        // Eq. 6 once more over the output bin: a bolt that slipped out on the way (or a grasp
        // that only check 1 saw) would otherwise count as placed with nothing placed.
        let before_place = self.check(4)?;
        if let Some(c) = self.current().checks.as_mut() {
            c.before_place = Some(before_place);
        }
        if before_place <= g.l2_threshold {
            // Still held on arrival, it slipped out while the hand stood over the bin.
            let at = watch.and_then(|w| w.emptied_at).unwrap_or(self.cmd);
            self.current().emptied_at_xy = Some([at.x, at.y]);
            // A bolt that slipped out over the output bin (half its length inside the walls)
            // fell where it was being taken.
            let margin = self.p.object().length_mm / 2.0;
            if inside_bin(out, at.x, at.y, margin) {
                self.emit_end(outcome);
                self.open()?;
                self.hold(RELEASE_S)?;
                return Ok(AttemptEnd::Placed);
            }
            // Open back over the pick bin, not here: whatever Eq. 6 missed must not land in the
            // output bin unseen.
            let bin = &self.p.rig().bin;
            let back = over_bin(bin, bin.center_mm[2] + self.p.control().approach_height_mm);
            self.transit(back)?;
            self.drop_back(false)?;
            return self.end(outcome, RetryReason::LostInTransport);
        }
        self.emit_end(outcome);
        self.open()?;
        self.hold(RELEASE_S)?;
        Ok(AttemptEnd::Placed)
    }

    /// One move-and-stop from where the hand is; its trace and the bolts really held at its end
    /// (sim only).
    fn move_and_stop(&mut self) -> Result<(crate::trace::Trace, Option<u32>), Halt> {
        let period = self.p.period_s();
        let cfg = self.p.move_stop().clone();
        let mut last = None;
        let (trace, end) = move_and_stop(&mut self.m, &cfg, self.cmd, period, &mut |s| {
            last = Some(*s)
        })?;
        self.cmd = end;
        if let Some(s) = last {
            self.last = s;
        }
        Ok((trace, self.m.ground_truth().map(|t| t.held)))
    }

    /// Record the attempt's class, tell the listeners, and ask for a retry.
    fn end(&mut self, outcome: AttemptOutcome, reason: RetryReason) -> Result<AttemptEnd, Halt> {
        self.current().outcome = Some(outcome);
        self.emit_end(outcome);
        Ok(AttemptEnd::Retry(reason))
    }

    fn emit_end(&mut self, outcome: AttemptOutcome) {
        let (attempt, start_xy) = (self.attempt, self.current().start_xy);
        self.m.emit(Event::AttemptEnded {
            attempt,
            start_xy,
            outcome,
        });
    }

    /// Eq. 6 grasp check `which` on the hand held still for [`SETTLE_S`]: its l2 norm, also sent
    /// as an event.
    fn check(&mut self, which: u8) -> Result<f64, Halt> {
        let l2 = l2_norm(&self.hold(SETTLE_S)?);
        let threshold = self.p.grasp().l2_threshold;
        self.m.emit(Event::GraspCheck {
            which,
            l2,
            threshold,
        });
        Ok(l2)
    }

    /// One cycle of Eqs. 1–5 on the newest sample: correct the set-point, send it, read the next.
    fn feedback_step(&mut self, s: &Sample, blind: bool) -> Result<Sample, Halt> {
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
    fn descend(&mut self) -> Result<Seated, Halt> {
        self.enter(Phase::Descent);
        let k = self.p.control().clone();
        let sensor = self.p.sensor().clone();
        let t0 = self.now();
        let mut conv = Convergence::default();
        let mut contact = false;
        let mut s = self.last;
        loop {
            s = self.feedback_step(&s, !contact)?;
            if !contact && touches(&s, &sensor) {
                contact = true;
                let t = self.now();
                let pose = self.cmd;
                self.top_contact_z = Some(self.top_contact_z.map_or(pose.z, |z| z.max(pose.z)));
                self.current().contact_s = Some(t);
                self.m.emit(Event::Contact { t, pose });
                self.enter(Phase::Feedback);
            }
            if contact && conv.update(&s, &k, sensor.depression_rest_mm) {
                self.current().converged = true;
                break;
            }
            if self.now() - t0 > k.feedback_timeout_s {
                break;
            }
        }
        let (converged, pose) = (self.current().converged, self.cmd);
        if !contact {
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
    fn close_under_feedback(&mut self) -> Result<Closed, Halt> {
        let g = self.p.grasp().clone();
        let k = self.p.control().clone();
        let rest = self.p.sensor().depression_rest_mm;
        self.m.grip(g.close_force_n, g.close_speed_mm_s)?;
        let limit = g.open_width_mm / g.close_speed_mm_s * 4.0 + 1.0;
        let sum = |s: &Sample| s.fingers[0].d + s.fingers[1].d;
        let base = sum(&self.last);
        let t0 = self.now();
        let mut s = self.last;
        let mut n = 0u64;
        let mut trace = Vec::new();
        let mut rode = false;
        let mut paused = false;
        loop {
            s = self.feedback_step(&s, false)?;
            if n.is_multiple_of(CLOSE_TRACE_EVERY) && trace.len() < CLOSE_TRACE_MAX {
                trace.push((sum(&s) * 1000.0).round() / 1000.0);
            }
            n += 1;
            if sum(&s) - base > g.ride_margin_mm {
                rode = true;
                break;
            }
            // A tip that slid off the bolt it rested on and touches nothing (no press, no side
            // load) waits for Eqs. 3–4 to lower it back onto the pile before the jaws go on.
            let free = |i: usize| {
                s.fingers[i].d <= rest + k.load_margin_mm && s.fingers[i].t1.abs() < GRIP_TILT_DEG
            };
            let want_pause = free(0) || free(1);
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

    /// Open over the pick bin (the hand is above it whenever a grasp is rejected). A grasp
    /// that the checks found empty opens without waiting for anything to fall.
    fn drop_back(&mut self, release: bool) -> Result<(), Halt> {
        self.enter(Phase::DropBack);
        self.open()?;
        if release {
            self.hold(RELEASE_S)?;
        }
        Ok(())
    }
}

/// How the close ended.
enum Closed {
    /// d1 + d2 rose past the ride margin.
    RodeOver,
    /// The fingertips met.
    Shut,
    /// The jaws stopped on something (or the close timed out) with a gap between the tips.
    Gripping,
}

/// How the descent ended.
enum Seated {
    NoContact,
    Timeout { one_finger: bool },
    Yes,
}

/// A fingertip touches something: both sheets together pressed more than four depression steps
/// past rest. Tilts are no sign of contact here: an empty fingertip rings by several tilt steps
/// (≈ 0.5°) after every stop of the hand.
fn touches(s: &Sample, sensor: &crate::profile::SensorSection) -> bool {
    let [a, b] = s.fingers;
    a.d + b.d - 2.0 * sensor.depression_rest_mm > 4.0 * sensor.depression_step_mm + 1e-9
}
