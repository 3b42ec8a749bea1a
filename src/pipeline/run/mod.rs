//! The state machine itself. Every rig call goes through [`Meter`] (rig time, live sample events,
//! budget and stop).

use super::geometry::{over_bin, random_start};
use super::meter::Meter;
use super::{
    Attempt, AttemptOutcome, Event, Phase, PhaseTimes, PipelineError, RetryReason, TaskEnd,
    TaskOutcome,
};
use crate::counting::CountEstimator;
use crate::grasp::{GraspChecks, l2_norm};
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Rig, RigError};
use crate::rng::Rng;
use crate::sensor::Sample;
use std::sync::atomic::AtomicBool;

mod count;
mod moves;
mod place;
mod seat;

use moves::Weighing;
use place::GripWatch;
use seat::{Drawn, Seated};

/// Stream index of the pipeline's own random numbers (start points) under the task seed, so they
/// never coincide with the rig's noise stream seeded from the same task seed.
const PIPELINE_STREAM: u64 = 0x5049_434B; // "PICK"
/// Wait after a move or a jaw stop before a grasp check reads the sensors: the stop's transient.
const SETTLE_S: f64 = 0.1;
/// Wait after opening over a bin so released bolts have landed before the hand moves on.
const RELEASE_S: f64 = 0.4;
/// Fingertip gap at which the jaws count as shut on nothing, mm (well under any bolt's width).
const SHUT_WIDTH_MM: f64 = 0.5;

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
        outside_seen: truth0.map(|t| t.lost),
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
    run.note_dropped_outside();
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
        bin_check: None,
    })
}

/// Why the state machine left early.
enum Halt {
    Rig(RigError),
    Estimator(crate::counting::CountError),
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
    /// Bolts outside both bins when last counted (sim only).
    outside_seen: Option<u32>,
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

    /// Charge the bolts that came to lie outside both bins since the last count to the attempt
    /// before: read as the next attempt begins (or the task ends), when what it spilled has
    /// landed.
    fn note_dropped_outside(&mut self) {
        let Some(now) = self.m.ground_truth().map(|t| t.lost) else {
            return;
        };
        let before = self.outside_seen.replace(now).unwrap_or(now);
        if let Some(a) = self.attempts.last_mut() {
            a.dropped_outside += now.saturating_sub(before);
        }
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

    /// The jaws held nothing (`outcome` says how it showed): they reopen on the way to the next
    /// start.
    fn reopen_empty(&mut self, outcome: AttemptOutcome) -> Result<AttemptEnd, Halt> {
        self.start_opening()?;
        self.end(outcome, RetryReason::NotGrasped)
    }

    fn attempt_once(&mut self) -> Result<AttemptEnd, Halt> {
        // After a ride-over the tips are still in the pile: seat again where they are.
        let reseat = std::mem::take(&mut self.reseat);
        self.note_dropped_outside();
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
            ..Attempt::default()
        });
        let attempt = self.attempt;
        self.m.emit(Event::AttemptStarted { attempt, start });

        self.enter(Phase::Approach);
        let g = self.p.grasp().clone();
        self.start_opening()?;
        if !reseat {
            self.transit_empty(start)?;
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
        self.current().between_tips = self.m.between_tips();
        let mut drawn = self.close_and_draw(false)?;
        if let (Drawn::ShutOnLift { close_z }, true) = (drawn, g.straddle_after_lift_shut) {
            // What slid out of the tips on the way up lies where they closed: go back down
            // there, straddle it and close once more (once per attempt).
            self.current().regripped = true;
            self.enter(Phase::Close);
            self.back_down_to(close_z)?;
            drawn = self.close_and_draw(true)?;
        }
        let after_close = match drawn {
            Drawn::RodeOver => {
                self.open()?;
                self.reseat = !reseat;
                return self.end(AttemptOutcome::RodeOver, RetryReason::RodeOver);
            }
            Drawn::Shut => {
                // The fingertips met: nothing can be between them, so there is nothing to lift
                // or check. Reopen and start over elsewhere.
                return self.reopen_empty(AttemptOutcome::ClosedOnAir);
            }
            Drawn::ShutOnLift { .. } => {
                // Nothing between the tips: no further lift, no check 2.
                self.current().held_after_lift = self.m.ground_truth().map(|t| t.held);
                return self.reopen_empty(AttemptOutcome::ShutOnLift);
            }
            Drawn::Clear { after_close } => after_close,
        };
        let lifted = Pose {
            z: self.cmd.z + (g.lift_mm - g.check_lift_mm),
            ..self.cmd
        };
        // Not at the travel speed: in the sim a bolt held by the tip edges is shaken loose more
        // often on a 200 mm/s lift than on an 80 mm/s one.
        self.line(lifted, g.lift_speed_mm_s)?;
        // Check 2 at the top of the lift, where the move-and-stop would begin: a grasp already
        // lost is dropped back here instead of being carried to the move-and-stop start.
        let (before_move, weighing) = self.check_weighing(2)?;
        let checks = GraspChecks {
            after_close,
            before_move,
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
        // One bolt cannot hold the jaws wider than its own size: whatever spreads them further
        // is more than one, in either condition and before the time of a move-and-stop.
        if let (Some(max), Some(w)) = (g.max_grip_width_mm, self.current().grip_width_mm)
            && w > max
        {
            self.drop_back(true)?;
            return self.end(outcome, RetryReason::TooWide);
        }
        // Nor can it stretch the sheets by more than its own weight. A sheet clipped at the
        // sensor's lowest reading reads less stretch than it bears: clipping never makes one
        // bolt weigh two.
        if let Some(max) = g.max_load_bolts {
            let rest = self.p.sensor().depression_rest_mm;
            let load = (2.0 * rest - weighing.mean_d_sum_mm) / self.p.bolt_load_mm();
            self.current().load_bolts = Some((load * 100.0).round() / 100.0);
            self.current().load_saturated = weighing.d_saturated;
            if load > max {
                self.drop_back(true)?;
                return self.end(outcome, RetryReason::TooHeavy);
            }
        }

        if let Some(est) = self.est
            && let Some(retry) = self.count_held(est, outcome)?
        {
            return Ok(retry);
        }
        self.transport_and_place(outcome)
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
        self.check_weighing(which).map(|(l2, _)| l2)
    }

    /// [`Self::check`], also weighing what the sheets carry over its hold.
    fn check_weighing(&mut self, which: u8) -> Result<(f64, Weighing), Halt> {
        let (s, weighing) = self.hold_weighing(SETTLE_S)?;
        let l2 = l2_norm(&s);
        let threshold = self.p.grasp().l2_threshold;
        self.m.emit(Event::GraspCheck {
            which,
            l2,
            threshold,
        });
        Ok((l2, weighing))
    }

    /// Open where the hand is, over the pick bin (wherever a grasp is rejected before the
    /// move-and-stop). A grasp that the checks found empty opens without waiting for anything to
    /// fall.
    fn drop_back(&mut self, release: bool) -> Result<(), Halt> {
        self.enter(Phase::DropBack);
        self.open_and_release(release)
    }

    /// [`Self::drop_back`] over the middle of the pick bin: the move-and-stop ends near a wall
    /// (or beyond one), where a bolt let go could land on the rim or the table.
    fn drop_back_into_the_pile(&mut self, release: bool) -> Result<(), Halt> {
        self.enter(Phase::DropBack);
        let over = over_bin(&self.p.rig().bin, self.cmd.z);
        self.transit(over)?;
        self.open_and_release(release)
    }

    fn open_and_release(&mut self, release: bool) -> Result<(), Halt> {
        self.open()?;
        if release {
            self.hold(RELEASE_S)?;
        }
        Ok(())
    }
}
