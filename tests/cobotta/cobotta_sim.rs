//! The physics simulation behind the virtual COBOTTA: a move-and-stop commanded through b-CAP
//! slave mode and read back through the TK-01 serial driver shows the fingertips ringing, exactly
//! as the simulated rig does when driven directly.

use crate::common::cobotta::{cobotta_profile, serve, slack_guarded};
use ffpick::hw::virtual_cobotta::Options;
use ffpick::movestop::move_and_stop;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Rig, SensorStream};
use ffpick::safety::Guarded;
use ffpick::sim::SimRig;

fn spread(v: &[f64]) -> f64 {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

#[test]
fn a_move_and_stop_through_the_virtual_cobotta_rings_the_fingers() {
    let base = cobotta_profile();
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, profile) = serve(&base, sim, Options::default(), |_| {});
    // Shared CI machine: a watchdog with slack (see common::cobotta::SLACK_WATCHDOG_MS); 250 ms
    // is enough for one move.
    let mut rig = slack_guarded(&profile, 250.0);
    let start = rig.pose();
    let before = server.with_rig(|r| r.pose()).unwrap();
    assert!(start.distance_mm(&before) < 1e-6, "{start} vs {before}");
    let (trace, end) = move_and_stop(
        &mut rig,
        profile.move_stop(),
        start,
        profile.period_s(),
        &mut |_| {},
    )
    .unwrap();
    // The virtual arm arrives (bounded wait: a busy machine is slow).
    let t0 = std::time::Instant::now();
    while server.with_rig(|r| r.pose()).unwrap().distance_mm(&end) >= 0.5 {
        rig.next_sample().unwrap();
        assert!(t0.elapsed().as_secs() < 5, "arm never arrived at {end}");
    }
    let t21 = trace.channel_by_name("t21").unwrap();
    let t22 = trace.channel_by_name("t22").unwrap();
    eprintln!(
        "t21 spread {:.2}°, t22 spread {:.2}°, {} samples, health {:?}",
        spread(&t21),
        spread(&t22),
        trace.len(),
        rig.link_health()
    );
    assert!(spread(&t21) > 0.5 && spread(&t22) > 0.5);
    // The same excitation on the simulated rig driven directly, for the log: over the wire the
    // ringing is larger on a busy machine (a stalled client freezes the set-point while the world
    // runs on, and the hand then stops at its acceleration limit) — a real-time effect, so it is
    // reported, not asserted.
    let mut direct = Guarded::new(SimRig::new(&base).unwrap(), &base);
    let p0 = direct.pose();
    let (dtrace, _) = move_and_stop(
        &mut direct,
        base.move_stop(),
        p0,
        base.period_s(),
        &mut |_| {},
    )
    .unwrap();
    let d21 = spread(&dtrace.channel_by_name("t21").unwrap());
    eprintln!("direct t21 spread {d21:.2}°");
    assert!(d21 > 0.5);
    assert_eq!(rig.link_health().frames_malformed, 0);
    rig.shutdown().unwrap();
}

#[test]
fn the_guard_leaves_a_simulated_move_and_stop_bit_identical() {
    let p = Profile::load("profiles/m6-sim.toml").unwrap();
    let mut bare = SimRig::new(&p).unwrap();
    let mut guarded = Guarded::new(SimRig::new(&p).unwrap(), &p);
    let (s0, s1) = (bare.pose(), guarded.pose());
    assert_eq!(s0, s1);
    let (a, _) = move_and_stop(&mut bare, p.move_stop(), s0, p.period_s(), &mut |_| {}).unwrap();
    let (b, _) = move_and_stop(&mut guarded, p.move_stop(), s1, p.period_s(), &mut |_| {}).unwrap();
    assert_eq!(a.to_csv(), b.to_csv());
    assert_eq!(guarded.stats.limited_cycles, 0);
}
