//! The one rig as the TUI's jobs see it: [`TappedRig`] shows every sample live, paces it at 1×
//! and refuses samples after a quit; [`SharedRig`] hands that one rig to a campaign runner's
//! thread (a real COBOTTA takes one connection only).

use super::event::AppEvent;
use super::pacing::Pacer;
use super::shared::RunControl;
use crate::pose::Pose;
use crate::rig::{Arm, GraspPose, Gripper, LinkHealth, Rig, RigError, SensorStream};
use crate::sensor::Sample;
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// Sample batches go to the UI at most this often (the UI draws at most 20 frames a second).
const FLUSH: Duration = Duration::from_millis(50);

/// Wraps the rig so that every sample the pipeline (or a capture) consumes is also shown live,
/// an abort (quit) stops a job at the next sample, and at 1× no sample is handed on before its
/// time.
pub struct TappedRig {
    inner: Box<dyn Rig>,
    events: Sender<AppEvent>,
    control: RunControl,
    batch: Vec<Sample>,
    last_flush: Instant,
    pacer: Pacer,
}

impl TappedRig {
    pub fn new(inner: Box<dyn Rig>, events: Sender<AppEvent>, control: RunControl) -> TappedRig {
        TappedRig {
            inner,
            events,
            control,
            batch: Vec::new(),
            last_flush: Instant::now(),
            pacer: Pacer::default(),
        }
    }

    /// Send what is batched now.
    pub fn flush(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let samples = std::mem::take(&mut self.batch);
        let _ = self.events.send(AppEvent::Samples {
            samples,
            pose: self.inner.pose(),
            health: self.inner.link_health(),
        });
        self.last_flush = Instant::now();
    }
}

impl SensorStream for TappedRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        if self.control.is_aborted() {
            let _ = self.inner.halt();
            return Err(RigError::Stopped);
        }
        let s = self.inner.next_sample()?;
        if self.control.is_realtime() {
            let wait = self.pacer.delay(s.t, Instant::now());
            if !wait.is_zero() {
                std::thread::sleep(wait);
            }
        } else {
            self.pacer.reset();
        }
        self.batch.push(s);
        if self.last_flush.elapsed() >= FLUSH {
            self.flush();
        }
        Ok(s)
    }
    fn link_health(&self) -> LinkHealth {
        self.inner.link_health()
    }
}

impl Arm for TappedRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.inner.servo(target)
    }
    fn pose(&self) -> Pose {
        self.inner.pose()
    }
    fn halt(&mut self) -> Result<(), RigError> {
        self.inner.halt()
    }
}

impl Gripper for TappedRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.inner.open_to(width_mm, speed_mm_s)
    }
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.inner.grip(force_n, speed_mm_s)
    }
    fn jaw_width(&self) -> f64 {
        self.inner.jaw_width()
    }
    fn jaws_busy(&self) -> bool {
        self.inner.jaws_busy()
    }
}

impl Rig for TappedRig {
    fn describe(&self) -> String {
        self.inner.describe()
    }
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.inner.begin_task(task_seed)
    }
    fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        self.inner.stage_grasp(count, pose)
    }
    fn ground_truth(&self) -> Option<crate::rig::GroundTruth> {
        self.inner.ground_truth()
    }
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.inner.shutdown()
    }
}

/// The one rig, shared so that a campaign's rig factory can hand it to the runner's thread
/// (a real COBOTTA takes one connection only). Uncontended: one user at a time.
#[derive(Clone)]
pub struct SharedRig(Arc<Mutex<TappedRig>>);

impl SharedRig {
    pub fn new(rig: TappedRig) -> SharedRig {
        SharedRig(Arc::new(Mutex::new(rig)))
    }

    pub fn lock(&self) -> MutexGuard<'_, TappedRig> {
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl SensorStream for SharedRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.lock().next_sample()
    }
    fn link_health(&self) -> LinkHealth {
        self.lock().link_health()
    }
}

impl Arm for SharedRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.lock().servo(target)
    }
    fn pose(&self) -> Pose {
        self.lock().pose()
    }
    fn halt(&mut self) -> Result<(), RigError> {
        self.lock().halt()
    }
}

impl Gripper for SharedRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.lock().open_to(width_mm, speed_mm_s)
    }
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.lock().grip(force_n, speed_mm_s)
    }
    fn jaw_width(&self) -> f64 {
        self.lock().jaw_width()
    }
    fn jaws_busy(&self) -> bool {
        self.lock().jaws_busy()
    }
}

impl Rig for SharedRig {
    fn describe(&self) -> String {
        self.lock().describe()
    }
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.lock().begin_task(task_seed)
    }
    fn stage_grasp(&mut self, count: u32, pose: GraspPose) -> Result<(), RigError> {
        self.lock().stage_grasp(count, pose)
    }
    fn ground_truth(&self) -> Option<crate::rig::GroundTruth> {
        self.lock().ground_truth()
    }
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.lock().shutdown()
    }
}
