//! The virtual COBOTTA says when its world falls behind real time, and by how much, so a
//! client's watchdog trip can be told from a server that stopped sending.

use crate::common::cobotta::{cobotta_profile, serve};
use crate::common::slow_rig::StallOnce;
use ffpick::hw::virtual_cobotta::Options;
use ffpick::rigs::kinematic::KinematicRig;
use std::time::{Duration, Instant};

#[test]
fn a_stalled_world_is_counted_and_logged_with_how_far_it_fell_behind() {
    let base = cobotta_profile();
    let stalled = StallOnce {
        inner: KinematicRig::new(&base, KinematicRig::home(&base)),
        at: 20,
        stall: Duration::from_millis(60),
        every: None,
        samples: 0,
    };
    let (server, _p) = serve(&base, Box::new(stalled), Options::default(), |_| {});
    let t0 = Instant::now();
    while server.samples() < 40 {
        assert!(t0.elapsed() < Duration::from_secs(20), "no samples");
        std::thread::sleep(Duration::from_millis(5));
    }
    let late = server.lateness();
    assert!(late.slips >= 1, "{late:?}");
    assert!(late.worst_slip_ms >= 50.0, "{late:?}");
    assert!(late.behind_ms >= late.worst_slip_ms, "{late:?}");
    assert!(late.worst_gap_ms >= 60.0, "{late:?}");
    assert!(late.long_gaps >= 1, "{late:?}");
    let log = server.log();
    assert!(
        log.iter()
            .any(|l| l.starts_with("late: physics fell ") && l.contains("ms behind real time")),
        "{log:#?}"
    );
}
