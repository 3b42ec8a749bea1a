//! A first run that cannot hurt, one implementation for the CLI and the TUI:
//!
//! - [`dry_run`]: the profile with every move scaled to a percentage of its speed — transits,
//!   approach, feedback steps, lifts, the move-and-stop — and the safety limits with them, marked
//!   `cell.dry_run_pct` so its records say they are rehearsals, not measurements;
//! - [`Air`]: a rig wrapper that does everything but close the jaws;
//! - [`Stepped`] with its [`StepGate`]: stops before each pipeline phase, says where the next move
//!   goes, and waits for the operator's key (next, or abort — the caller then retracts).

use crate::pipeline::{Event, Phase};
use crate::pose::Pose;
use crate::profile::{Profile, ProfileError};
use crate::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use crate::sensor::Sample;
use crate::sync::lock;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::{Arc, Mutex};

/// `profile` with every move at `pct` % of its speed. Speeds scale by f = pct/100, the
/// move-and-stop's acceleration by f² (the same path, slower), the feedback's per-cycle steps
/// and gains by f; time limits (feedback timeout, task budget, the recorded window) stretch by
/// 1/f. Validated: a percentage too small for a limit is refused with that limit named.
pub fn dry_run(profile: &Profile, pct: f64) -> Result<Profile, ProfileError> {
    let f = pct / 100.0;
    profile.edited(|r| {
        let k = &mut r.control;
        for g in [
            &mut k.kx, &mut k.ky, &mut k.kyd, &mut k.kz, &mut k.krx, &mut k.krz,
        ] {
            *g *= f;
        }
        k.max_step_mm *= f;
        k.max_step_deg *= f;
        k.approach_speed_mm_s *= f;
        k.feedback_timeout_s /= f;
        let g = &mut r.grasp;
        g.lift_speed_mm_s *= f;
        g.check_lift_speed_mm_s *= f;
        g.travel_speed_mm_s *= f;
        g.empty_accel_mm_s2 = g.empty_accel_mm_s2.map(|a| a * f);
        let m = &mut r.move_stop;
        m.speed_mm_s *= f;
        m.accel_mm_s2 *= f * f;
        m.window_s = (m.window_s / f).min(10.0);
        r.safety.max_speed_mm_s *= f;
        r.safety.max_accel_mm_s2 = (r.safety.max_accel_mm_s2 * f).max(1.0);
        if let Some(c) = r.rig.cobotta.as_mut() {
            c.ext_speed_pct = c.ext_speed_pct.map(|v| (v * f).max(1.0));
        }
        r.campaign.task_budget_s /= f;
        r.cell.get_or_insert_with(Default::default).dry_run_pct = Some(pct);
    })
}

/// "dry run at 20 % of every speed: not a measurement", for profiles made by [`dry_run`].
pub fn dry_run_label(profile: &Profile) -> Option<String> {
    profile
        .cell()
        .dry_run_pct
        .map(|p| format!("dry run at {p:.0} % of every speed: a rehearsal, not a measurement"))
}

/// Does everything but close the jaws: a grip leaves them as they are (open), so the pipeline
/// runs its approach, descent, feedback, close and checks on air and nothing is ever held.
pub struct Air<R: Rig> {
    pub inner: R,
    /// Grips skipped.
    pub skipped: u64,
}

impl<R: Rig> Air<R> {
    pub fn new(inner: R) -> Air<R> {
        Air { inner, skipped: 0 }
    }
}

impl<R: Rig> SensorStream for Air<R> {
    crate::forward_rig!(self.inner => SensorStream);
}
impl<R: Rig> Arm for Air<R> {
    crate::forward_rig!(self.inner => Arm);
}
impl<R: Rig> Gripper for Air<R> {
    fn grip(&mut self, _force_n: f64, _speed_mm_s: f64) -> Result<(), RigError> {
        self.skipped += 1;
        tracing::info!(
            "air run: close skipped, jaws stay at {:.1} mm",
            self.inner.jaw_width()
        );
        Ok(())
    }
    crate::forward_rig!(self.inner => open_to, jaw_width, jaws_busy);
}
impl<R: Rig> Rig for Air<R> {
    fn describe(&self) -> String {
        format!("{} (air run: jaws never close)", self.inner.describe())
    }
    crate::forward_rig!(
        self.inner => begin_task, stage_grasp, ground_truth, between_tips, shutdown, watch_halt,
        clear_fault
    );
}

/// The operator's answer at a step stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKey {
    /// Enter: run the phase.
    Next,
    /// Esc: abort (the pick ends with [`RigError::Stopped`]; retract after).
    Abort,
}

/// Where the pipeline stopped and where its next move goes.
#[derive(Debug, Clone, PartialEq)]
pub struct StepStop {
    pub phase: Phase,
    pub hand: Pose,
    pub next: String,
}

/// What the next phase does with the hand, from the profile. Pure.
pub fn next_move(profile: &Profile, phase: Phase, hand: Pose, start: Option<Pose>) -> String {
    let rig = profile.rig();
    let p = |q: Pose| format!("({:.1}, {:.1}, {:.1}) mm", q.x, q.y, q.z);
    match phase {
        Phase::Approach => match start {
            Some(s) => format!(
                "open the jaws, move to the start point {} over the pick bin",
                p(s)
            ),
            None => "open the jaws, move over the pick bin".into(),
        },
        Phase::Descent => format!(
            "straight down from z {:.1} toward the pile (bin floor z {:.1} mm) until a tip touches",
            hand.z, rig.bin.center_mm[2]
        ),
        Phase::Feedback => format!("Eqs. 1–5 walk the tips into the pile around {}", p(hand)),
        Phase::Close => "close the jaws (the arm holds still)".into(),
        Phase::Lift => format!("straight up {:.0} mm", profile.grasp().lift_mm),
        Phase::MoveStop => format!(
            "to the move-and-stop start {}, then {:.0} mm along the bin and stop",
            p(crate::pipeline::move_stop_start(profile, hand.z)),
            profile.move_stop().distance_mm
        ),
        Phase::Transport => format!(
            "over the output bin ({:.1}, {:.1}) mm at z {:.1}",
            rig.output_bin.center_mm[0], rig.output_bin.center_mm[1], hand.z
        ),
        Phase::Place => "open the jaws over the output bin".into(),
        Phase::DropBack => "over the pick bin's centre, open the jaws".into(),
    }
}

/// Shared between the event hook (which sees phases begin) and the [`Stepped`] rig (which holds
/// the arm until the key comes).
pub struct StepGate {
    profile: Profile,
    state: Mutex<GateState>,
    keys: Mutex<Receiver<StepKey>>,
    on_stop: Box<dyn Fn(&StepStop) + Send + Sync>,
}

#[derive(Default)]
struct GateState {
    pending: Option<Phase>,
    start: Option<Pose>,
}

impl StepGate {
    /// A gate reading keys from `keys`; `on_stop` shows each stop (a prompt, a TUI line).
    pub fn new(
        profile: &Profile,
        keys: Receiver<StepKey>,
        on_stop: impl Fn(&StepStop) + Send + Sync + 'static,
    ) -> Arc<StepGate> {
        Arc::new(StepGate {
            profile: profile.clone(),
            state: Mutex::new(GateState::default()),
            keys: Mutex::new(keys),
            on_stop: Box::new(on_stop),
        })
    }

    /// Feed every pipeline event here: a phase that begins stops at the rig's next call.
    pub fn observe(&self, e: &Event) {
        let mut s = lock(&self.state);
        match e {
            Event::AttemptStarted { start, .. } => s.start = Some(*start),
            Event::PhaseEntered { phase, .. } => s.pending = Some(*phase),
            _ => {}
        }
    }
}

/// The rig of a step run: before the first call of each phase it holds the arm (samples keep
/// flowing, so no watchdog trips) until the gate's key says next or abort.
pub struct Stepped<R: Rig> {
    pub inner: R,
    gate: Arc<StepGate>,
}

impl<R: Rig> Stepped<R> {
    pub fn new(inner: R, gate: Arc<StepGate>) -> Stepped<R> {
        Stepped { inner, gate }
    }

    fn wait(&mut self) -> Result<(), RigError> {
        let (phase, start) = {
            let mut s = lock(&self.gate.state);
            match s.pending.take() {
                Some(p) => (p, s.start),
                None => return Ok(()),
            }
        };
        let hand = self.inner.pose();
        let next = next_move(&self.gate.profile, phase, hand, start);
        (self.gate.on_stop)(&StepStop { phase, hand, next });
        loop {
            match lock(&self.gate.keys).try_recv() {
                Ok(StepKey::Next) => return Ok(()),
                Ok(StepKey::Abort) | Err(TryRecvError::Disconnected) => {
                    return Err(RigError::Stopped);
                }
                Err(TryRecvError::Empty) => {
                    self.inner.next_sample()?;
                }
            }
        }
    }
}

impl<R: Rig> SensorStream for Stepped<R> {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.wait()?;
        self.inner.next_sample()
    }
    crate::forward_rig!(self.inner => link_health);
}
impl<R: Rig> Arm for Stepped<R> {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.wait()?;
        self.inner.servo(target)
    }
    crate::forward_rig!(self.inner => pose, halt);
}
impl<R: Rig> Gripper for Stepped<R> {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.wait()?;
        self.inner.open_to(width_mm, speed_mm_s)
    }
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.wait()?;
        self.inner.grip(force_n, speed_mm_s)
    }
    crate::forward_rig!(self.inner => jaw_width, jaws_busy);
}
impl<R: Rig> Rig for Stepped<R> {
    crate::forward_rig!(self.inner => Rig);
}

/// `factory`'s rigs wrapped for an air run and/or a step run (the guard stays innermost).
pub fn wrap_factory(
    factory: Box<crate::campaign::RigFactory<'static>>,
    air: bool,
    gate: Option<Arc<StepGate>>,
) -> Box<crate::campaign::RigFactory<'static>> {
    if !air && gate.is_none() {
        return factory;
    }
    Box::new(move || {
        let mut rig = factory()?;
        if air {
            rig = Box::new(Air::new(rig));
        }
        if let Some(g) = &gate {
            rig = Box::new(Stepped::new(rig, g.clone()));
        }
        Ok(rig)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigs::kinematic::KinematicRig;
    use crate::safety::Guarded;

    fn profile(name: &str) -> Profile {
        Profile::load(format!(
            "{}/profiles/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap()
    }

    #[test]
    fn a_dry_run_scales_every_speed_and_says_it_is_no_measurement() {
        let p = profile("m6-cobotta");
        let d = dry_run(&p, 20.0).unwrap();
        assert!((d.move_stop().speed_mm_s - 48.0).abs() < 1e-9);
        assert!((d.move_stop().accel_mm_s2 - 96.0).abs() < 1e-9);
        assert!((d.grasp().travel_speed_mm_s - 40.0).abs() < 1e-9);
        assert!((d.safety().max_speed_mm_s - 50.0).abs() < 1e-9);
        assert!((d.control().approach_speed_mm_s - 4.0).abs() < 1e-9);
        assert!((d.campaign().task_budget_s - 450.0).abs() < 1e-9);
        assert_eq!(d.rig().cobotta.as_ref().unwrap().ext_speed_pct, [20.0; 3]);
        assert!(dry_run_label(&d).unwrap().contains("not a measurement"));
        assert_eq!(dry_run_label(&p), None);
        // Too slow for the recorded window: refused, the key named.
        let e = dry_run(&p, 5.0).unwrap_err().to_string();
        assert!(e.contains("move_stop.window_s"), "{e}");
    }

    #[test]
    fn an_air_run_never_closes_the_jaws() {
        let p = profile("m6-sim");
        let home = KinematicRig::home(&p);
        let mut rig = Air::new(Guarded::new(KinematicRig::new(&p, home), &p));
        rig.open_to(16.0, 1000.0).unwrap();
        for _ in 0..10 {
            rig.next_sample().unwrap();
        }
        rig.grip(0.5, 20.0).unwrap();
        for _ in 0..10 {
            rig.next_sample().unwrap();
        }
        assert_eq!((rig.jaw_width(), rig.skipped), (16.0, 1));
    }

    #[test]
    fn a_step_stop_holds_until_the_key_and_abort_stops() {
        let p = profile("m6-sim");
        let home = KinematicRig::home(&p);
        let (tx, rx) = std::sync::mpsc::channel();
        let seen = Arc::new(Mutex::new(Vec::new()));
        let gate = {
            let seen = seen.clone();
            StepGate::new(&p, rx, move |s: &StepStop| lock(&seen).push(s.clone()))
        };
        let mut rig = Stepped::new(KinematicRig::new(&p, home), gate.clone());
        gate.observe(&Event::PhaseEntered {
            attempt: 1,
            phase: Phase::Lift,
            t: 0.0,
        });
        tx.send(StepKey::Next).unwrap();
        rig.servo(home.translated_local(0.0, 0.0, 1.0)).unwrap();
        assert_eq!(lock(&seen).len(), 1);
        assert_eq!(lock(&seen)[0].next, "straight up 60 mm");
        // No stop pending: calls pass.
        rig.next_sample().unwrap();
        gate.observe(&Event::PhaseEntered {
            attempt: 1,
            phase: Phase::Transport,
            t: 0.0,
        });
        tx.send(StepKey::Abort).unwrap();
        assert_eq!(rig.next_sample(), Err(RigError::Stopped));
        assert!(lock(&seen)[1].next.starts_with("over the output bin"));
    }
}
