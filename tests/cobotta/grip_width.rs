//! The jaws' width behind HandMoveH: in force mode the jaws move whenever the held object does
//! (a bolt that slides out lets them shut) with the controller no longer busy, so the COBOTTA
//! rig keeps reading the width while it grips — the lift's shut-on-lift check depends on it.

use crate::common::cobotta::{serve_kinematic, slack_guarded};
use ffpick::hw::virtual_cobotta::FaultPlan;
use ffpick::rig::{Gripper, Rig};
use std::time::{Duration, Instant};

fn wait_until(rig: &mut impl Rig, what: &str, done: impl Fn(&dyn Rig) -> bool) {
    let t0 = Instant::now();
    while !done(&*rig) {
        rig.next_sample().unwrap();
        assert!(t0.elapsed() < Duration::from_secs(10), "{what}");
    }
}

#[test]
fn the_jaw_width_is_read_while_gripping_after_the_jaws_stopped() {
    let (server, p) = serve_kinematic(FaultPlan::default(), |_| {});
    let mut rig = slack_guarded(&p, 1000.0);
    rig.grip(10.0, 20.0).unwrap();
    wait_until(&mut rig, "the grip never ended", |r| {
        !r.jaws_busy() && r.jaw_width() < 0.01
    });
    // The jaws open under the grip (the controller is not asked to move them, so not busy for
    // the client): the width it reports follows.
    server.with_rig(|r| r.open_to(8.0, 100.0).unwrap()).unwrap();
    wait_until(&mut rig, "the width was never read again", |r| {
        (r.jaw_width() - 8.0).abs() < 0.01
    });
    assert!(!rig.jaws_busy());
    rig.shutdown().unwrap();
}
