//! The rig as the pick state machine sees it: every call forwarded, rig time counted from the
//! samples, live sample events sent, and "budget spent" / "stop requested" turned into an early
//! exit from whatever move is running.

use super::Event;
use crate::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use crate::sensor::Sample;
use std::sync::atomic::{AtomicBool, Ordering};

/// The rig as the state machine sees it: time keeping, live events, budget and stop.
pub(super) struct Meter<'a> {
    pub(super) inner: &'a mut dyn Rig,
    pub(super) stop: &'a AtomicBool,
    pub(super) on_event: &'a mut (dyn FnMut(&Event) + Send),
    pub(super) t_first: Option<f64>,
    pub(super) t_last: f64,
    pub(super) samples: u64,
    pub(super) period: f64,
    pub(super) budget_s: f64,
    pub(super) over_budget: bool,
    pub(super) stop_seen: bool,
    /// The profile's `sensor.tare`, subtracted from every sample the state machine reads.
    pub(super) tare: Option<crate::profile::SensorOffsets>,
}

impl Meter<'_> {
    /// Rig time since the task began: the first sample counts one period.
    pub(super) fn elapsed(&self) -> f64 {
        match self.t_first {
            Some(t0) => self.t_last - t0 + self.period,
            None => 0.0,
        }
    }

    pub(super) fn emit(&mut self, e: Event) {
        (self.on_event)(&e);
    }
}

impl SensorStream for Meter<'_> {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        if self.stop.load(Ordering::Relaxed) {
            self.stop_seen = true;
            return Err(RigError::Stopped);
        }
        let s = self.inner.next_sample()?;
        let s = match &self.tare {
            Some(tare) => s.tared(tare),
            None => s,
        };
        self.t_first.get_or_insert(s.t);
        self.t_last = s.t;
        self.samples += 1;
        if self.samples.is_multiple_of(super::SAMPLE_EVENT_EVERY) {
            let pose = self.inner.pose();
            (self.on_event)(&Event::Sample { sample: s, pose });
        }
        if self.elapsed() > self.budget_s {
            self.over_budget = true;
            return Err(RigError::Stopped);
        }
        Ok(s)
    }
    crate::forward_rig!(self.inner => link_health);
}

// Everything else reaches the rig unchanged — `begin_task`, `stage_grasp` and `shutdown` too (a
// shutdown through the meter must leave slave mode, not just halt).
impl Arm for Meter<'_> {
    crate::forward_rig!(self.inner => Arm);
}
impl Gripper for Meter<'_> {
    crate::forward_rig!(self.inner => Gripper);
}
impl Rig for Meter<'_> {
    crate::forward_rig!(self.inner => Rig);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Profile;
    use crate::rig::GraspPose;
    use crate::rigs::kinematic::KinematicRig;

    /// The kinematic rig, logging the calls whose default would hide a missing forward.
    struct Spy {
        rig: KinematicRig,
        calls: Vec<String>,
    }

    impl SensorStream for Spy {
        crate::forward_rig!(self.rig => SensorStream);
    }
    impl Arm for Spy {
        fn halt(&mut self) -> Result<(), RigError> {
            self.calls.push("halt".into());
            self.rig.halt()
        }
        crate::forward_rig!(self.rig => servo, pose);
    }
    impl Gripper for Spy {
        crate::forward_rig!(self.rig => Gripper);
    }
    impl Rig for Spy {
        fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
            self.calls.push(format!("begin_task {task_seed}"));
            Ok(())
        }
        fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
            self.calls
                .push(format!("stage_grasp {count} {}", pose.number()));
            Ok(())
        }
        fn shutdown(&mut self) -> Result<(), RigError> {
            self.calls.push("shutdown".into());
            Ok(())
        }
        crate::forward_rig!(self.rig => describe, ground_truth, between_tips, watch_halt, clear_fault);
    }

    #[test]
    fn every_rig_call_reaches_the_rig_unchanged() {
        let p =
            Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml")).unwrap();
        let home = KinematicRig::home(&p);
        let mut spy = Spy {
            rig: KinematicRig::new(&p, home),
            calls: Vec::new(),
        };
        let stop = AtomicBool::new(false);
        let mut on_event = |_: &Event| {};
        let mut m = Meter {
            inner: &mut spy,
            stop: &stop,
            on_event: &mut on_event,
            t_first: None,
            t_last: 0.0,
            samples: 0,
            period: p.period_s(),
            budget_s: 1.0,
            over_budget: false,
            stop_seen: false,
            tare: None,
        };
        m.begin_task(7).unwrap();
        m.stage_grasp(2, GraspPose::ShaftVertical).unwrap();
        m.halt().unwrap();
        m.shutdown().unwrap();
        assert_eq!(m.describe(), "kinematic test rig");
        assert_eq!(m.pose(), home);
        assert_eq!(
            spy.calls,
            ["begin_task 7", "stage_grasp 2 4", "halt", "shutdown"]
        );
    }
}
