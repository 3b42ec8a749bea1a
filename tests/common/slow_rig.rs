//! A backing rig that stalls once: sample `at` takes `stall` of real time (a descheduled or
//! overloaded world), every other sample is the wrapped rig's own.

use ffpick::rig::{Rig, RigError, SensorStream};
use ffpick::sensor::Sample;
use std::time::Duration;

pub struct StallOnce<R: Rig> {
    pub inner: R,
    pub at: u64,
    pub stall: Duration,
    pub samples: u64,
}

impl<R: Rig> SensorStream for StallOnce<R> {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.samples += 1;
        if self.samples == self.at {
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
