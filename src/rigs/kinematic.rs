//! A kinematic rig: an arm in free space. The hand follows its set-point within the profile's
//! speed limit, the jaws move at the commanded speed, the sensors read an unloaded sheet plus
//! seeded noise — no bolts, no contacts, no physics. It backs the virtual COBOTTA when asked for
//! ([`super::Backing::Kinematic`]) and stands in for an arm in tests of the b-CAP link and the
//! wrappers. (The tests' pile rig, `tests/common/pile_rig.rs`, adds a toy pile and ringing on top of the same
//! idea for the pipeline tests.)

use crate::hw::cobotta::JAW_STROKE_MM;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use crate::rng::Rng;
use crate::sensor::{Deflection, Sample, Tk01};

pub struct KinematicRig {
    tk: Tk01,
    rng: Rng,
    period_s: f64,
    seq: u64,
    pose: Pose,
    setpoint: Pose,
    max_speed: f64,
    jaw: f64,
    jaw_target: f64,
    jaw_speed: f64,
    pub halts: u64,
}

impl KinematicRig {
    pub fn new(profile: &Profile, start: Pose) -> KinematicRig {
        KinematicRig {
            tk: Tk01::new(profile.sensor()),
            rng: Rng::new(profile.rig().sim.as_ref().map(|s| s.seed).unwrap_or(1)),
            period_s: profile.period_s(),
            seq: 0,
            pose: start,
            setpoint: start,
            max_speed: profile.safety().max_speed_mm_s,
            jaw: JAW_STROKE_MM,
            jaw_target: JAW_STROKE_MM,
            jaw_speed: 20.0,
            halts: 0,
        }
    }

    /// A start pose above the profile's bin.
    pub fn home(profile: &Profile) -> Pose {
        let b = &profile.rig().bin;
        Pose::at(
            b.center_mm[0],
            b.center_mm[1],
            b.center_mm[2] + b.size_mm[2] + profile.control().approach_height_mm,
        )
    }
}

impl SensorStream for KinematicRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        let d = self.pose.step_mm(&self.setpoint);
        let max = self.max_speed * self.period_s;
        self.pose = if d <= max {
            self.setpoint
        } else {
            self.pose.lerp(&self.setpoint, max / d)
        };
        let dj = self.jaw_target - self.jaw;
        let mj = self.jaw_speed * self.period_s;
        self.jaw += dj.clamp(-mj, mj);
        let s = self.tk.sample(
            self.seq,
            self.seq as f64 * self.period_s,
            [Deflection::default(); 2],
            Some(&mut self.rng),
        );
        self.seq += 1;
        Ok(s)
    }
}

impl Arm for KinematicRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.setpoint = target;
        Ok(())
    }
    fn pose(&self) -> Pose {
        self.pose
    }
    fn halt(&mut self) -> Result<(), RigError> {
        self.halts += 1;
        self.setpoint = self.pose;
        Ok(())
    }
}

impl Gripper for KinematicRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.jaw_target = width_mm.clamp(0.0, JAW_STROKE_MM);
        self.jaw_speed = speed_mm_s.max(1.0);
        Ok(())
    }
    fn grip(&mut self, _force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.jaw_target = 0.0;
        self.jaw_speed = speed_mm_s.max(1.0);
        Ok(())
    }
    fn jaw_width(&self) -> f64 {
        self.jaw
    }
    fn jaws_busy(&self) -> bool {
        (self.jaw - self.jaw_target).abs() > 1e-9
    }
}

impl Rig for KinematicRig {
    fn describe(&self) -> String {
        "kinematic test rig".into()
    }
}
