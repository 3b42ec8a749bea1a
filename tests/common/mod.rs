//! Shared helpers of the integration tests: staged move-and-stop runs and spectra on the
//! simulation, the pile test rig ([`pile_rig`]), a fake rig with no physics ([`fake_rig`]), and
//! the COBOTTA tests' start-up ([`cobotta`]).
#![allow(dead_code)]

pub mod cobotta;
pub mod doctor;
pub mod fake_rig;
pub mod finger_world;
pub mod phases;
pub mod pile_rig;
pub mod seating;
pub mod slow_rig;
pub mod world;

use ffpick::movestop::move_and_stop;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, GraspPose, GroundTruth, Rig};
use ffpick::sim::SimRig;
use ffpick::trace::Trace;

/// Run `cmd` (an `ffpick` invocation) and return its output; fails the test with its stderr
/// if it did not succeed.
pub fn run_ok(cmd: &mut std::process::Command) -> std::process::Output {
    let out = cmd.output().expect("run ffpick");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub fn profile(name: &str) -> Profile {
    Profile::load(format!(
        "{}/profiles/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("profile")
}

/// A profile with a small pile (the pile is not the point of the test) and no sensor noise
/// unless asked for.
pub fn small(name: &str, bolts: u32) -> Profile {
    profile(name)
        .edited(|r| {
            if let Some(s) = r.rig.sim.as_mut() {
                s.bolts = bolts;
            }
        })
        .expect("edited profile")
}

/// Stage `count` bolts in `pose`, run the profile's move-and-stop; the trace and the truth after.
pub fn staged_movestop(
    p: &Profile,
    count: u32,
    pose: GraspPose,
    task: u64,
) -> (Trace, GroundTruth) {
    let mut rig = SimRig::new(p).expect("rig");
    rig.begin_task(task).expect("task");
    rig.stage_nominal(count, pose).expect("stage");
    let start = rig.pose();
    let (trace, _) =
        move_and_stop(&mut rig, p.move_stop(), start, p.period_s(), &mut |_| {}).expect("move");
    (trace, rig.ground_truth().expect("truth"))
}

#[allow(unused_imports)] // each test binary uses a different subset
pub use ffpick::estimate::ringing::{RINGING_S, band_energy, dominant_hz, t2};

/// The ringing after the stop of the profile's move-and-stop (see
/// [`ffpick::estimate::ringing::after_stop`]).
pub fn after_stop(p: &Profile, trace: &Trace) -> Vec<f64> {
    ffpick::estimate::ringing::after_stop(p.move_stop(), trace)
}

/// Time from the trace start at which the hand has stopped.
pub fn stop_time(p: &Profile) -> f64 {
    ffpick::estimate::ringing::stop_time(p.move_stop())
}
