//! The small traits through which the pipeline drives any rig — the physics simulation, the real
//! COBOTTA with TK-01 sensors, or a replay. Time is the sensor stream: the pipeline advances one
//! 5 ms sample at a time, so a simulated rig runs as fast as it can compute and stays deterministic.
//!
//! A wrapper around a rig (the safety guard, the pipeline's meter, a recorder, a shared handle)
//! writes only the calls it changes and forwards the rest with [`crate::forward_rig!`].

use crate::pose::Pose;
use crate::sensor::Sample;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    #[error("sensor link: {0}")]
    Sensor(String),
    #[error("sensor watchdog: no fresh sample for {0:.1} ms while moving; arm halted")]
    Watchdog(f64),
    #[error("robot: {0}")]
    Robot(String),
    #[error("command refused: {0}")]
    Refused(String),
    #[error("{0} is not available on this rig")]
    Unsupported(&'static str),
    #[error("stopped by the operator")]
    Stopped,
    /// Halt now (the operator's key or `HaltFlag::request`): the arm was stopped at once.
    #[error("halted by the operator (halt now)")]
    Halted,
    #[error("simulation: {0}")]
    Sim(String),
}

/// Streams both fingers' TK-01 readings. `next_sample` is the pipeline's clock tick: a real rig
/// blocks until the next frame pair arrives; a simulated one steps physics to the next 5 ms.
pub trait SensorStream {
    fn next_sample(&mut self) -> Result<Sample, RigError>;
    /// Frame and timing statistics of the link (all zero on a simulated rig).
    fn link_health(&self) -> LinkHealth {
        LinkHealth::default()
    }
}

/// Cartesian motion of the hand.
pub trait Arm {
    /// The newest set-point; the rig tracks it from the next sample on within its own speed and
    /// acceleration limits (slave mode on the COBOTTA). Out-of-workspace targets are refused.
    fn servo(&mut self, target: Pose) -> Result<(), RigError>;
    /// Last measured (or simulated) hand pose.
    fn pose(&self) -> Pose;
    /// Stop now and hold position.
    fn halt(&mut self) -> Result<(), RigError>;
}

/// The parallel electric gripper carrying the two F-Fingers.
pub trait Gripper {
    /// Position mode: move the jaws to `width_mm` between fingertips.
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError>;
    /// Force mode: close until the jaws push with `force_n` (or reach their stroke end).
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError>;
    fn jaw_width(&self) -> f64;
    /// True while the jaws are still travelling.
    fn jaws_busy(&self) -> bool;
}

/// The paper's four single-bolt grasp poses (Fig. 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
pub enum GraspPose {
    /// Pose 1: head grasped, bolt horizontal.
    HeadHorizontal = 1,
    /// Pose 2: head grasped, bolt vertical.
    HeadVertical = 2,
    /// Pose 3: shaft grasped, bolt horizontal.
    ShaftHorizontal = 3,
    /// Pose 4: shaft grasped, bolt vertical.
    ShaftVertical = 4,
}

impl GraspPose {
    pub const ALL: [GraspPose; 4] = [
        GraspPose::HeadHorizontal,
        GraspPose::HeadVertical,
        GraspPose::ShaftHorizontal,
        GraspPose::ShaftVertical,
    ];

    pub fn number(self) -> u8 {
        self as u8
    }

    pub fn from_number(n: u8) -> Option<GraspPose> {
        GraspPose::ALL.get((n as usize).wrapping_sub(1)).copied()
    }

    pub fn describe(self) -> &'static str {
        match self {
            GraspPose::HeadHorizontal => "head grasped, bolt horizontal",
            GraspPose::HeadVertical => "head grasped, bolt vertical",
            GraspPose::ShaftHorizontal => "shaft grasped, bolt horizontal",
            GraspPose::ShaftVertical => "shaft grasped, bolt vertical",
        }
    }
}

/// What really happened, known only to a simulated rig; used for scoring, never by the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Bolts currently held between the fingertips (lifted clear of everything else).
    pub held: u32,
    /// Bolts lying in the output bin.
    pub in_output_bin: u32,
    /// Bolts outside both bins (dropped on the table).
    pub lost: u32,
}

/// What lay between the fingertips as a close began, known only to a simulated rig: a
/// diagnostic of why closes hold or not, never used by the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BetweenTips {
    /// Bolts whose shaft passes between the fingertips' inner faces (within the tips' width).
    pub bolts: u32,
    /// Height of the highest such shaft axis over the lower fingertip bottom, mm; a shaft is
    /// pinched across its middle only when this is above zero.
    pub top_axis_mm: Option<f64>,
}

/// Frame counters and loop timing of a real sensor link.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LinkHealth {
    pub frames_ok: u64,
    pub frames_malformed: u64,
    pub frames_out_of_range: u64,
    pub frames_dropped: u64,
    /// Measured sample rate, Hz.
    pub rate_hz: f64,
    /// Sample period jitter percentiles, ms.
    pub jitter_p50_ms: f64,
    pub jitter_p99_ms: f64,
    pub jitter_max_ms: f64,
    /// Cycles whose period exceeded 1.5 × the nominal one.
    pub missed_cycles: u64,
}

/// A complete rig.
pub trait Rig: SensorStream + Arm + Gripper + Send {
    /// A short description for screens and records ("sim M6 60 bolts seed 1", "COBOTTA 192.168.0.1").
    fn describe(&self) -> String;

    /// Start task `task_seed`: a simulated rig restores its settled pile and reseeds its noise, so
    /// tasks are independent of each other and of the order they run in. No-op on real hardware.
    fn begin_task(&mut self, _task_seed: u64) -> Result<(), RigError> {
        Ok(())
    }

    /// Put `count` bolts between the open fingers in `pose` and close (dataset capture). On the real
    /// rig the technician does this by hand, so it is unsupported there.
    fn stage_grasp(&mut self, _count: u32, _pose: GraspPose) -> Result<(), RigError> {
        Err(RigError::Unsupported("staged grasps"))
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        None
    }

    fn between_tips(&self) -> Option<BetweenTips> {
        None
    }

    /// Orderly end of use: halt, leave slave mode, release the arm. Called on quit and on errors.
    fn shutdown(&mut self) -> Result<(), RigError> {
        self.halt()
    }

    /// Also halt the arm on every request of `flag`, from a thread of the rig's own if it has one
    /// (the COBOTTA's robot thread, so a halt does not wait for the caller's next call).
    fn watch_halt(&mut self, _flag: &crate::halt::HaltFlag) {}

    /// Forget a latched fault (the safety guard's) so the hand can be moved away from where it
    /// halted, e.g. retracted; the world and the task are left as they are. No-op by default.
    fn clear_fault(&mut self) {}
}

// `Box<dyn Rig>` is a rig too, so `Guarded<Box<dyn Rig>>` works for any rig chosen at run time.
crate::forward_rig!(impl[T: Rig + ?Sized] Box<T> => **self);

/// Writes the forwarding methods of a rig wrapper — the one place rig delegation is spelled out.
///
/// A wrapper (a guard, a meter, a recorder, a shared handle) changes a few rig calls and passes
/// the rest to the rig it wraps. Write the calls it changes by hand and let this macro write the
/// rest. The first argument names the inner rig as `self.field`, `self.method()` (anything that
/// derefs to a rig, e.g. a `MutexGuard`) or `**self` (a `Box`); after `=>` come the methods to
/// forward, or a trait name for all of that trait's own methods:
///
/// | name           | forwards                                                        |
/// |----------------|-----------------------------------------------------------------|
/// | `SensorStream` | `next_sample`, `link_health`                                    |
/// | `Arm`          | `servo`, `pose`, `halt`                                         |
/// | `Gripper`      | `open_to`, `grip`, `jaw_width`, `jaws_busy`                     |
/// | `Rig`          | `describe`, `begin_task`, `stage_grasp`, `ground_truth`, `between_tips`, `shutdown`, `watch_halt`, `clear_fault` |
///
/// Inside an impl block it writes methods of that impl:
///
/// ```
/// use ffpick::rig::{Arm, Gripper, Rig, RigError, SensorStream};
/// use ffpick::sensor::Sample;
///
/// /// Counts the samples its rig hands out.
/// struct Counting<R: Rig> {
///     inner: R,
///     samples: u64,
/// }
///
/// impl<R: Rig> SensorStream for Counting<R> {
///     fn next_sample(&mut self) -> Result<Sample, RigError> {
///         self.samples += 1;
///         self.inner.next_sample()
///     }
///     ffpick::forward_rig!(self.inner => link_health);
/// }
/// impl<R: Rig> Arm for Counting<R> {
///     ffpick::forward_rig!(self.inner => Arm);
/// }
/// impl<R: Rig> Gripper for Counting<R> {
///     ffpick::forward_rig!(self.inner => Gripper);
/// }
/// impl<R: Rig> Rig for Counting<R> {
///     ffpick::forward_rig!(self.inner => Rig);
/// }
/// ```
///
/// A wrapper that changes nothing gets all four impls in one line; generics go in brackets:
/// `forward_rig!(impl[T: Rig + ?Sized] Box<T> => **self);`,
/// `forward_rig!(impl[] SharedRig => self.lock());`.
///
/// A method that is neither written nor forwarded falls back to the trait's default (e.g.
/// `shutdown` becomes `halt`), which is how a wrapper silently loses a call: forward by trait name
/// unless the wrapper really changes a method.
#[macro_export]
macro_rules! forward_rig {
    // All four traits, everything forwarded.
    (impl [$($g:tt)*] $ty:ty => $($inner:tt)+) => {
        impl<$($g)*> $crate::rig::SensorStream for $ty {
            $crate::forward_rig!($($inner)+ => SensorStream);
        }
        impl<$($g)*> $crate::rig::Arm for $ty {
            $crate::forward_rig!($($inner)+ => Arm);
        }
        impl<$($g)*> $crate::rig::Gripper for $ty {
            $crate::forward_rig!($($inner)+ => Gripper);
        }
        impl<$($g)*> $crate::rig::Rig for $ty {
            $crate::forward_rig!($($inner)+ => Rig);
        }
    };
    // Inside an impl block. The caller's `self` token cannot be used in the methods written here
    // (macro hygiene), so the receiver is kept as a tag and rebuilt with this macro's `self`.
    (**self => $($name:ident),+ $(,)?) => {
        $($crate::forward_rig!(@name deref $name);)+
    };
    (self . $($path:tt)+) => {
        $crate::forward_rig!(@split [] $($path)+);
    };
    (@split $path:tt => $($name:ident),+ $(,)?) => {
        $($crate::forward_rig!(@name (field $path) $name);)+
    };
    (@split [$($path:tt)*] $next:tt $($rest:tt)*) => {
        $crate::forward_rig!(@split [$($path)* $next] $($rest)*);
    };
    // Trait names stand for their methods.
    (@name $r:tt SensorStream) => {
        $crate::forward_rig!(@name $r next_sample);
        $crate::forward_rig!(@name $r link_health);
    };
    (@name $r:tt Arm) => {
        $crate::forward_rig!(@name $r servo);
        $crate::forward_rig!(@name $r pose);
        $crate::forward_rig!(@name $r halt);
    };
    (@name $r:tt Gripper) => {
        $crate::forward_rig!(@name $r open_to);
        $crate::forward_rig!(@name $r grip);
        $crate::forward_rig!(@name $r jaw_width);
        $crate::forward_rig!(@name $r jaws_busy);
    };
    (@name $r:tt Rig) => {
        $crate::forward_rig!(@name $r describe);
        $crate::forward_rig!(@name $r begin_task);
        $crate::forward_rig!(@name $r stage_grasp);
        $crate::forward_rig!(@name $r ground_truth);
        $crate::forward_rig!(@name $r between_tips);
        $crate::forward_rig!(@name $r shutdown);
        $crate::forward_rig!(@name $r watch_halt);
        $crate::forward_rig!(@name $r clear_fault);
    };
    // One method each, with the trait's signature.
    (@name $r:tt next_sample) => {
        fn next_sample(&mut self) -> ::core::result::Result<$crate::sensor::Sample, $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::SensorStream as _;
            $crate::forward_rig!(@recv self $r).next_sample()
        }
    };
    (@name $r:tt link_health) => {
        fn link_health(&self) -> $crate::rig::LinkHealth {
            #[allow(unused_imports)]
            use $crate::rig::SensorStream as _;
            $crate::forward_rig!(@recv self $r).link_health()
        }
    };
    (@name $r:tt servo) => {
        fn servo(&mut self, target: $crate::pose::Pose) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Arm as _;
            $crate::forward_rig!(@recv self $r).servo(target)
        }
    };
    (@name $r:tt pose) => {
        fn pose(&self) -> $crate::pose::Pose {
            #[allow(unused_imports)]
            use $crate::rig::Arm as _;
            $crate::forward_rig!(@recv self $r).pose()
        }
    };
    (@name $r:tt halt) => {
        fn halt(&mut self) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Arm as _;
            $crate::forward_rig!(@recv self $r).halt()
        }
    };
    (@name $r:tt open_to) => {
        fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Gripper as _;
            $crate::forward_rig!(@recv self $r).open_to(width_mm, speed_mm_s)
        }
    };
    (@name $r:tt grip) => {
        fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Gripper as _;
            $crate::forward_rig!(@recv self $r).grip(force_n, speed_mm_s)
        }
    };
    (@name $r:tt jaw_width) => {
        fn jaw_width(&self) -> f64 {
            #[allow(unused_imports)]
            use $crate::rig::Gripper as _;
            $crate::forward_rig!(@recv self $r).jaw_width()
        }
    };
    (@name $r:tt jaws_busy) => {
        fn jaws_busy(&self) -> bool {
            #[allow(unused_imports)]
            use $crate::rig::Gripper as _;
            $crate::forward_rig!(@recv self $r).jaws_busy()
        }
    };
    (@name $r:tt describe) => {
        fn describe(&self) -> ::std::string::String {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).describe()
        }
    };
    (@name $r:tt begin_task) => {
        fn begin_task(&mut self, task_seed: u64) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).begin_task(task_seed)
        }
    };
    (@name $r:tt stage_grasp) => {
        fn stage_grasp(
            &mut self,
            count: u32,
            pose: $crate::rig::GraspPose,
        ) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).stage_grasp(count, pose)
        }
    };
    (@name $r:tt ground_truth) => {
        fn ground_truth(&self) -> ::core::option::Option<$crate::rig::GroundTruth> {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).ground_truth()
        }
    };
    (@name $r:tt between_tips) => {
        fn between_tips(&self) -> ::core::option::Option<$crate::rig::BetweenTips> {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).between_tips()
        }
    };
    (@name $r:tt shutdown) => {
        fn shutdown(&mut self) -> ::core::result::Result<(), $crate::rig::RigError> {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).shutdown()
        }
    };
    (@name $r:tt watch_halt) => {
        fn watch_halt(&mut self, flag: &$crate::halt::HaltFlag) {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).watch_halt(flag)
        }
    };
    (@name $r:tt clear_fault) => {
        fn clear_fault(&mut self) {
            #[allow(unused_imports)]
            use $crate::rig::Rig as _;
            $crate::forward_rig!(@recv self $r).clear_fault()
        }
    };
    // The inner rig; `$s` is the `self` of the method being written. Method-call syntax so that
    // a field, a `&mut dyn Rig`, a `MutexGuard` and a `Box` all deref to the rig.
    (@recv $s:ident deref) => { (**$s) };
    (@recv $s:ident (field [$($path:tt)+])) => { $s.$($path)+ };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Profile;
    use crate::rigs::kinematic::KinematicRig;
    use std::sync::{Arc, Mutex, MutexGuard};

    /// A shared handle, forwarded whole through a lock, as the TUI shares its rig.
    struct Shared(Arc<Mutex<KinematicRig>>);

    impl Shared {
        fn lock(&self) -> MutexGuard<'_, KinematicRig> {
            crate::sync::lock(&self.0)
        }
    }

    crate::forward_rig!(impl[] Shared => self.lock());

    #[test]
    fn a_boxed_shared_handle_forwards_every_call() {
        let p =
            Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml")).unwrap();
        let home = KinematicRig::home(&p);
        let inner = Arc::new(Mutex::new(KinematicRig::new(&p, home)));
        let mut rig: Box<dyn Rig> = Box::new(Shared(inner.clone()));
        let to = home.translated_local(0.0, 0.0, 0.5);
        rig.servo(to).unwrap();
        assert_eq!(rig.next_sample().unwrap().seq, 0);
        assert_eq!(rig.pose(), to);
        // From the 30 mm stroke at 5 mm a sample: busy for three samples, at 12 mm after four.
        rig.open_to(12.0, 1000.0).unwrap();
        for _ in 0..3 {
            rig.next_sample().unwrap();
            assert!(rig.jaws_busy());
        }
        rig.next_sample().unwrap();
        assert!(!rig.jaws_busy());
        assert_eq!(rig.jaw_width(), 12.0);
        assert_eq!(rig.describe(), "kinematic test rig");
        assert_eq!(rig.ground_truth(), None);
        rig.halt().unwrap();
        rig.shutdown().unwrap();
        // The kinematic rig's shutdown is its halt: both reached it.
        assert_eq!(inner.lock().unwrap().halts, 2);
        assert_eq!(
            rig.stage_grasp(1, GraspPose::HeadVertical),
            Err(RigError::Unsupported("staged grasps"))
        );
    }
}
