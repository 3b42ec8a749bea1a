//! The one rig as the TUI's jobs see it: [`TappedRig`] shows every sample live, paces it at 1×
//! and refuses samples after a quit; [`SharedRig`] hands that one rig to a campaign runner's
//! thread (a real COBOTTA takes one connection only).

use super::event::AppEvent;
use super::pacing::Pacer;
use super::shared::RunControl;
use crate::rig::{Arm, Gripper, Rig, RigError, SensorStream};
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
    crate::forward_rig!(self.inner => link_health);
}

impl Arm for TappedRig {
    crate::forward_rig!(self.inner => Arm);
}

impl Gripper for TappedRig {
    crate::forward_rig!(self.inner => Gripper);
}

impl Rig for TappedRig {
    crate::forward_rig!(self.inner => Rig);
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
        crate::sync::lock(&self.0)
    }
}

crate::forward_rig!(impl[] SharedRig => self.lock());
