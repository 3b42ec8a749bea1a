//! A world whose finger and sensors are not what the client's profile says (issue 41): the
//! simulation is built from a hidden world profile — the finger 0.6× or 1.5× as stiff, sensor
//! rests of 0.55 and 0.90 mm, finger 2's t1 mounted 0.4° off — and the client's pipeline drives
//! it. The sensor check finds the rests and the offset, identification the stiffness, and a
//! campaign on the identified, tared profile does as well as one on the world's own profile
//! while the client's untouched profile does worse. Run on the sim directly with the same
//! world/client split: ten real-time tasks through the virtual COBOTTA are too slow for CI, and
//! so are 3 × 10 simulated tasks in a debug build (the untared ones run to their budget), so the
//! campaign comparison is `#[ignore]`d here and run with `--release -- --ignored` for
//! docs/real-cell-finger.md.

use crate::common::finger_world::*;
use ffpick::identify::Identification;
use ffpick::profile::{Profile, SensorOffsets};

/// The sensor check and identification on the hidden world; returns the world, the client, the
/// identification and the tare.
fn measure_world(stiff: f64) -> (Profile, Profile, Identification, SensorOffsets) {
    let client = crate::common::profile("m6-sim");
    let world = hidden_world(&client, stiff);
    let report = sensor_check_on(&world, &client, 2.0);
    let (r1, r2) = (report.channels[4].mean, report.channels[5].mean);
    let tare = report.tare(client.sensor());
    eprintln!("{stiff}×: rests {r1:.3} / {r2:.3} mm, tare {tare:?}");
    assert!(
        (r1 - 0.55).abs() < 0.02 && (r2 - 0.90).abs() < 0.02,
        "rests {r1} / {r2}"
    );
    assert!((tare.finger2.t1_deg - 0.4).abs() < 0.1, "{tare:?}");
    assert!(tare.finger1.t1_deg.abs() < 0.1, "{tare:?}");
    let tared = client.edited(|r| r.sensor.tare = Some(tare)).unwrap();
    let (id, _) = identify_on(&empty_world(&world), &tared, 2);
    let s = world.sheet();
    let e = [
        rel_err(id.t2.stiffness, s.t2_stiffness_nm_per_rad),
        rel_err(id.d.stiffness, s.d_stiffness_n_per_m),
        rel_err(id.t1.stiffness, s.t1_stiffness_nm_per_rad),
        rel_err(id.t2.damping, s.t2_damping_nms_per_rad),
    ];
    eprintln!("{stiff}×: errors t2 k, d k, t1 k, t2 c: {e:.3?}");
    assert!(
        e[0] < 0.10 && e[1] < 0.10 && e[2] < 0.15 && e[3] < 0.30,
        "{e:.3?}"
    );
    (world, client, id, tare)
}

/// Ten tasks each on the world's own profile, the identified one and the untouched client's.
fn campaigns(stiff: f64) {
    let (world, client, id, tare) = measure_world(stiff);
    let identified = apply_identified(&client, &id, Some(tare));
    let own = campaign_on(&world, &world_truth(&world), 10);
    let ided = campaign_on(&world, &identified, 10);
    let untared = campaign_on(&world, &client, 10);
    eprintln!("{stiff}×: world's own {own:?}\nidentified {ided:?}\nuntared {untared:?}");
    assert!(
        ided.success + 1 >= own.success,
        "identified {ided:?} vs own {own:?}"
    );
    assert!(
        untared.success < ided.success,
        "untared {untared:?} vs identified {ided:?}"
    );
}

/// `world` with an empty bin: identification needs no pile.
fn empty_world(world: &ffpick::profile::Profile) -> ffpick::profile::Profile {
    world
        .edited(|r| r.rig.sim.as_mut().unwrap().bolts = 0)
        .unwrap()
}

#[test]
fn the_sensor_check_and_identification_find_a_softer_world_finger() {
    measure_world(0.6);
}

#[test]
fn the_sensor_check_and_identification_find_a_stiffer_world_finger() {
    measure_world(1.5);
}

#[test]
#[ignore = "3 × 10 sim tasks: run with --release -- --ignored (docs/real-cell-finger.md)"]
fn on_a_softer_world_the_identified_profile_picks_as_the_worlds_own_and_untared_worse() {
    campaigns(0.6);
}

#[test]
#[ignore = "3 × 10 sim tasks: run with --release -- --ignored (docs/real-cell-finger.md)"]
fn on_a_stiffer_world_the_identified_profile_picks_as_the_worlds_own_and_untared_worse() {
    campaigns(1.5);
}
