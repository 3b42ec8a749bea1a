//! The tare (issue 41): a TK-01 mounted 0.5° off on finger 2's t1 steers Eq. 2 — pressed on the
//! bin floor, the feedback leans the sheets until they really tilt −0.5° in sum (a sideways push
//! on whatever the tips stand on) — and the tare the sensor check measures puts the seating back
//! where a true sensor seats it.

use crate::common::finger_world::{empty_bin, sensor_check_on};
use crate::common::seating::dz_only_descent;
use ffpick::control::feedback;
use ffpick::profile::{ChannelOffsets, Profile, SensorOffsets};
use ffpick::rig::{Arm, Rig, SensorStream};

/// Seat on the empty bin's floor with `client`'s feedback on `world`'s sim; returns the hand's
/// sideways travel under Eqs. 1–5 (mm) and the sheets' real t1 (t11 + t12, degrees) at the end.
fn seat(world: &Profile, client: &Profile) -> (f64, f64) {
    let mut rig = ffpick::rigs::open_sim(world).unwrap();
    rig.begin_task(3).unwrap();
    let (mut target, _) = dz_only_descent(&mut rig, client);
    let y0 = rig.pose().y;
    let k = client.control();
    for _ in 0..600 {
        let raw = rig.next_sample().unwrap();
        let s = match &client.sensor().tare {
            Some(t) => raw.tared(t),
            None => raw,
        };
        target = feedback(&s, k, client.period_s()).apply(&target);
        rig.servo(target).unwrap();
    }
    let d = rig.inner().deflections();
    (rig.pose().y - y0, d[0].t1_deg + d[1].t1_deg)
}

#[test]
fn an_untared_t1_offset_leans_the_seated_sheets_and_the_tare_undoes_it() {
    let client = empty_bin("m6-sim");
    let world = client
        .edited(|r| {
            r.rig.sim.as_mut().unwrap().sensor_offsets = Some(SensorOffsets {
                finger1: ChannelOffsets::default(),
                finger2: ChannelOffsets {
                    t1_deg: 0.5,
                    ..ChannelOffsets::default()
                },
            })
        })
        .unwrap();
    let (dy_true, t1_true) = seat(&client, &client);
    let (dy_off, t1_off) = seat(&world, &client);
    let report = sensor_check_on(&world, &client, 2.0);
    let tare = report.tare(client.sensor());
    assert!((tare.finger2.t1_deg - 0.5).abs() < 0.05, "{tare:?}");
    let tared = client.edited(|r| r.sensor.tare = Some(tare)).unwrap();
    let (dy_tared, t1_tared) = seat(&world, &tared);
    eprintln!(
        "true sensor: dy {dy_true:.3} mm, t1 sum {t1_true:.3}°; 0.5° off: {dy_off:.3} mm, \
         {t1_off:.3}°; tared: {dy_tared:.3} mm, {t1_tared:.3}°"
    );
    // Eq. 2 settles the *reading* t11 + t12 on 0: untared, the sheets really lean −0.5° in sum.
    assert!(
        (t1_off + 0.5).abs() < 0.15,
        "untared: real t1 sum {t1_off:.3}°"
    );
    assert!(
        (t1_tared - t1_true).abs() < 0.1,
        "tared: {t1_tared:.3} vs {t1_true:.3}°"
    );
    assert!(
        (dy_tared - dy_true).abs() < 0.01,
        "tared: {dy_tared:.3} vs {dy_true:.3} mm"
    );
}
