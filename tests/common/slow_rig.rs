//! A backing rig that stalls: sample `at` (and, with `every`, each `every` samples after it)
//! takes `stall` of real time (a descheduled or overloaded world); every other sample is the
//! wrapped rig's own.

use ffpick::rig::{Rig, RigError, SensorStream};
use ffpick::sensor::Sample;
use std::time::Duration;

pub struct StallOnce<R: Rig> {
    pub inner: R,
    pub at: u64,
    pub stall: Duration,
    /// Stall again every this many samples (`None`: once).
    pub every: Option<u64>,
    pub samples: u64,
}

impl<R: Rig> SensorStream for StallOnce<R> {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.samples += 1;
        let again = self
            .every
            .is_some_and(|n| self.samples > self.at && (self.samples - self.at).is_multiple_of(n));
        if self.samples == self.at || again {
            std::thread::sleep(self.stall);
        }
        self.inner.next_sample()
    }
    ffpick::forward_rig!(self.inner => link_health);
}
impl<R: Rig> ffpick::rig::Arm for StallOnce<R> {
    ffpick::forward_rig!(self.inner => Arm);
}
impl<R: Rig> ffpick::rig::Gripper for StallOnce<R> {
    ffpick::forward_rig!(self.inner => Gripper);
}
impl<R: Rig> Rig for StallOnce<R> {
    ffpick::forward_rig!(self.inner => Rig);
}
