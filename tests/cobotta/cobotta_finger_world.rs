//! The sensor check through the virtual COBOTTA (issue 41): its backing simulation is built from
//! a hidden world profile — the finger 0.6× as stiff, sensor rests of 0.55 and 0.90 mm, finger
//! 2's t1 mounted 0.4° off — and the client reads both TK-01s over the pseudo-terminals with the
//! shipped cobotta profile, which says 0.30 mm and no offset.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, cobotta_profile, serve, slack_guarded};
use crate::common::finger_world::hidden_world;
use ffpick::app::identify::sensor_check;
use ffpick::hw::virtual_cobotta::Options;
use ffpick::rig::Rig;
use ffpick::rigs::{Backing, open_backing};

#[test]
fn the_sensor_check_finds_the_hidden_worlds_rests_and_t1_offset() {
    let client = cobotta_profile();
    let world = hidden_world(&client, 0.6)
        .edited(|r| r.rig.sim.as_mut().unwrap().bolts = 0)
        .unwrap();
    let backing = open_backing(&world, Backing::Sim).unwrap();
    let (server, profile) = serve(&client, backing, Options::default(), |_| {});
    let mut rig = slack_guarded(&profile, SLACK_WATCHDOG_MS);
    let (report, _) = sensor_check(&mut rig, &profile, 1.0, &mut |_| {}).unwrap();
    rig.shutdown().unwrap();
    drop(server);
    let tare = report.tare(profile.sensor());
    let (r1, r2) = (report.channels[4].mean, report.channels[5].mean);
    eprintln!(
        "rests {r1:.3} / {r2:.3} mm at {:.1} Hz, tare {tare:?}",
        report.rate_hz
    );
    assert!(
        (r1 - 0.55).abs() < 0.02 && (r2 - 0.90).abs() < 0.02,
        "rests {r1} / {r2}"
    );
    assert!((tare.finger2.t1_deg - 0.4).abs() < 0.1, "{tare:?}");
    assert!(tare.finger1.t1_deg.abs() < 0.1, "{tare:?}");
    assert!((tare.finger1.d_mm - 0.25).abs() < 0.02 && (tare.finger2.d_mm - 0.60).abs() < 0.02);
    assert!(report.samples >= 100, "{} samples in 1 s", report.samples);
}
