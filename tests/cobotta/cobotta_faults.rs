//! A misbehaving controller (the virtual COBOTTA's fault plan) against the real client stack:
//! keep-alive flood, wrong serial, trickled bytes, stall, dropped connection, error HRESULT, a
//! non-finite or out-of-box reported pose. Each must end with the arm halted (Robot_Halt
//! observed, on the session or over a fresh connection), an error naming the call, and the rig
//! shut down soon after the fault became detectable. Also: the set-points actually sent every
//! 8 ms stay inside the speed and acceleration limits.
//!
//! Time bounds are generous (3 s where the design needs ≲ 1 s) for a loaded 2-core machine.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, serve_kinematic, slack_guarded};
use ffpick::hw::CobottaRig;
use ffpick::hw::bcap::E_FAIL;
use ffpick::hw::cobotta::SLAVE_CYCLE;
use ffpick::hw::virtual_cobotta::{FaultPlan, Misbehave, VirtualCobotta};
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Rig, RigError, SensorStream};
use ffpick::safety::Guarded;
use std::time::{Duration, Instant};

const SLACK: Duration = Duration::from_secs(3);

fn start(faults: FaultPlan) -> (VirtualCobotta, Profile) {
    serve_kinematic(faults, |raw| {
        let c = raw.rig.cobotta.as_mut().unwrap();
        c.timeout_ms = 500;
        c.keepalive_cap_ms = 1000;
    })
}

fn guarded(profile: &Profile) -> Guarded<CobottaRig> {
    slack_guarded(profile, SLACK_WATCHDOG_MS)
}

/// The first log line starting with `prefix` at or after `from`.
fn position(log: &[String], from: usize, prefix: &str) -> Option<usize> {
    log.iter()
        .skip(from)
        .position(|l| l.starts_with(prefix))
        .map(|i| i + from)
}

/// Drive slowly along x until the rig fails; the error and when the server logged the fault.
fn drive_until_error(server: &VirtualCobotta, rig: &mut dyn Rig) -> (RigError, Instant) {
    let home = rig.pose();
    let t0 = Instant::now();
    let mut fault_at = None;
    let mut k: f64 = 0.0;
    loop {
        assert!(t0.elapsed() < Duration::from_secs(10), "no error surfaced");
        if fault_at.is_none() && position(&server.log(), 0, "fault:").is_some() {
            fault_at = Some(Instant::now());
        }
        k += 1.0;
        let p = home.translated_local((k * 0.05).min(40.0), 0.0, 0.0);
        if let Err(e) = rig.servo(p).and_then(|_| rig.next_sample().map(|_| ())) {
            return (e, fault_at.unwrap_or_else(Instant::now));
        }
    }
}

/// Run one fault: the error text, the time from the fault being logged to the error, the time
/// shutdown took, and the server log.
fn run(misbehave: FaultPlan, detectable_after: Duration) -> (String, Vec<String>) {
    let (server, profile) = start(misbehave);
    let mut rig = guarded(&profile);
    let (e, fault_at) = drive_until_error(&server, &mut rig);
    let to_error = fault_at.elapsed();
    let t = Instant::now();
    let _ = rig.shutdown();
    drop(rig);
    let to_gone = t.elapsed();
    assert!(
        to_error < detectable_after + SLACK,
        "{e}: surfaced {to_error:?} after the fault"
    );
    assert!(to_gone < SLACK, "{e}: shutdown took {to_gone:?}");
    // The halt may arrive over the fresh connection just after the error: wait, bounded.
    let t0 = Instant::now();
    loop {
        let log = server.log();
        let f = position(&log, 0, "fault:").expect("fault logged");
        if position(&log, f, "Robot_Halt").is_some() || t0.elapsed() > SLACK {
            return (e.to_string(), log);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn assert_halted(log: &[String]) {
    let f = position(log, 0, "fault:").unwrap();
    assert!(
        position(log, f, "Robot_Halt").is_some(),
        "no Robot_Halt after the fault: {log:#?}"
    );
}

fn misbehave(how: Misbehave) -> FaultPlan {
    FaultPlan {
        misbehave: Some((15, how)),
        ..FaultPlan::default()
    }
}

#[test]
fn a_keepalive_flood_ends_at_the_cap_and_halts_over_a_fresh_connection() {
    let (e, log) = run(misbehave(Misbehave::KeepaliveFlood), Duration::from_secs(1));
    assert_eq!(
        e,
        "robot: Robot_Execute \"slvMove\": still executing after 1000 ms of keep-alives (the cap)"
    );
    assert_halted(&log);
    // Over a fresh connection: the wedged one was dropped first.
    let f = position(&log, 0, "fault:").unwrap();
    let d = position(&log, f, "disconnected").expect("wedged link dropped");
    assert!(position(&log, d, "Service_Start").is_some(), "{log:#?}");
}

#[test]
fn a_wrong_serial_is_a_protocol_error_and_halts() {
    let (e, log) = run(misbehave(Misbehave::WrongSerial), Duration::ZERO);
    let nums: Vec<u32> = e
        .strip_prefix("robot: Robot_Execute \"slvMove\": reply carries serial ")
        .unwrap_or_else(|| panic!("{e}"))
        .split(" but the request was ")
        .map(|n| n.parse().unwrap())
        .collect();
    assert_eq!(nums[0], nums[1] + 1, "{e}");
    assert_halted(&log);
}

#[test]
fn trickled_bytes_time_out_and_halt() {
    let (e, log) = run(misbehave(Misbehave::Trickle), Duration::from_millis(500));
    assert_eq!(
        e,
        "robot: Robot_Execute \"slvMove\": no reply within 500 ms"
    );
    assert_halted(&log);
}

#[test]
fn a_stall_times_out_and_halts() {
    let (e, log) = run(
        FaultPlan {
            stall_after_slv_moves: Some(15),
            ..FaultPlan::default()
        },
        Duration::from_millis(500),
    );
    assert_eq!(
        e,
        "robot: Robot_Execute \"slvMove\": no reply within 500 ms"
    );
    // The controller's own 400 ms WDT may halt first; the client's fresh-connection halt follows.
    assert_halted(&log);
}

#[test]
fn a_dropped_connection_halts_over_a_fresh_one() {
    let (e, log) = run(
        FaultPlan {
            drop_after_slv_moves: Some(15),
            ..FaultPlan::default()
        },
        Duration::ZERO,
    );
    assert_eq!(e, "robot: Robot_Execute \"slvMove\": connection lost");
    assert_halted(&log);
}

#[test]
fn an_error_hresult_halts_on_the_session() {
    let (e, log) = run(
        FaultPlan {
            fail: Some(("slvMove".into(), 15, E_FAIL)),
            ..FaultPlan::default()
        },
        Duration::ZERO,
    );
    assert_eq!(
        e,
        "robot: Robot_Execute \"slvMove\" failed: HRESULT 0x80004005"
    );
    assert_halted(&log);
}

#[test]
fn a_non_finite_reported_pose_halts_and_nothing_moves_on_it() {
    let (e, log) = run(
        misbehave(Misbehave::ReportPosition([f64::NAN, 0.0, 100.0])),
        Duration::ZERO,
    );
    assert!(
        e.starts_with("robot: Robot_Execute \"slvMove\": reported pose is not 7 finite numbers"),
        "{e}"
    );
    assert_halted(&log);
}

#[test]
fn a_reported_pose_outside_the_box_halts() {
    let (e, log) = run(
        FaultPlan {
            misbehave: Some((15, Misbehave::ReportPosition([900.0, 0.0, 100.0]))),
            ..FaultPlan::default()
        },
        Duration::ZERO,
    );
    assert!(
        e.contains("reported pose (900.0, 0.0, 100.0)") && e.contains("refusing to move"),
        "{e}"
    );
    assert_halted(&log);
}

#[test]
fn every_sent_set_point_keeps_speed_and_acceleration_per_slave_cycle() {
    let (server, profile) = start(FaultPlan::default());
    let mut rig = guarded(&profile);
    let home = rig.pose();
    // Far enough to cruise at the limit: the guard steps every 5 ms, the slave cycle is 8 ms.
    let far = ffpick::pose::Pose {
        y: home.y + 100.0,
        ..home
    };
    rig.servo(far).unwrap();
    let t0 = Instant::now();
    while rig.pose().distance_mm(&far) > 0.01 {
        rig.next_sample().unwrap();
        assert!(t0.elapsed() < Duration::from_secs(10), "{}", rig.pose());
    }
    rig.shutdown().unwrap();
    // The arm was at rest at home before the first recorded set-point.
    let sent: Vec<_> = std::iter::once(home)
        .chain(server.slave_targets())
        .collect();
    assert!(sent.len() > 50, "{}", sent.len());
    let dt = SLAVE_CYCLE.as_secs_f64();
    let s = profile.safety();
    let (mut v_prev, mut vmax) = (0.0f64, 0.0f64);
    let ys: Vec<f64> = sent.iter().map(|p| p.y).collect();
    for (i, w) in sent.windows(2).enumerate() {
        let v = w[0].step_mm(&w[1]) / dt;
        assert!(
            v <= s.max_speed_mm_s * (1.0 + 1e-9),
            "{v} mm/s per 8 ms cycle"
        );
        assert!(
            v - v_prev <= s.max_accel_mm_s2 * dt * (1.0 + 1e-9) + 1e-9,
            "{v_prev} -> {v} mm/s in one 8 ms cycle at {i}: {:?}",
            &ys[i.saturating_sub(3)..(i + 4).min(ys.len())]
        );
        vmax = vmax.max(v);
        v_prev = v;
    }
    // It did cruise near the limit (else the check above proves nothing).
    assert!(vmax > 0.9 * s.max_speed_mm_s, "{vmax}");
}
