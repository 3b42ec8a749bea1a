//! The real client stack (b-CAP session, slave-mode robot thread, TK-01 serial driver) against the
//! virtual COBOTTA on loopback and pseudo-terminals, including a server that stalls, one that drops
//! the connection mid-move and one that answers with an error HRESULT. Each must end with the arm
//! halted and a message that names the failed call.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, serve_kinematic, slack_guarded};
use ffpick::hw::CobottaRig;
use ffpick::hw::bcap::E_FAIL;
use ffpick::hw::cobotta::{Session, from_cobotta, to_cobotta};
use ffpick::hw::virtual_cobotta::{FaultPlan, VirtualCobotta};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use ffpick::safety::Guarded;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

fn start(faults: FaultPlan) -> (VirtualCobotta, Profile) {
    serve_kinematic(faults, |raw| {
        raw.rig.cobotta.as_mut().unwrap().timeout_ms = 500;
    })
}

/// The rig with [`SLACK_WATCHDOG_MS`], unguarded.
fn connect(profile: &Profile) -> CobottaRig {
    CobottaRig::connect_with(profile, SLACK_WATCHDOG_MS).unwrap()
}

/// The rig with [`SLACK_WATCHDOG_MS`] behind the profile's other safety limits.
fn guarded(profile: &Profile) -> Guarded<CobottaRig> {
    slack_guarded(profile, SLACK_WATCHDOG_MS)
}

/// Position of `needle` in the log at or after `from`.
fn find(log: &[String], from: usize, needle: &str) -> Option<usize> {
    log.iter()
        .skip(from)
        .position(|l| l == needle)
        .map(|i| i + from)
}

fn assert_in_order(log: &[String], calls: &[&str]) {
    let mut at = 0;
    for c in calls {
        match find(log, at, c) {
            Some(i) => at = i + 1,
            None => panic!("{c} missing (after position {at}) in {log:#?}"),
        }
    }
}

/// Servo toward `to` along x, one small step per sample, until an error or `n` samples.
fn drive(rig: &mut dyn Rig, to: Pose, n: usize) -> Result<(), RigError> {
    let from = rig.pose();
    for k in 1..=n {
        let s = (k as f64 / n as f64).min(1.0);
        rig.servo(from.lerp(&to, s))?;
        rig.next_sample()?;
    }
    Ok(())
}

#[test]
fn pose_transform_is_tool_down_and_its_own_inverse() {
    let vertical = to_cobotta(&Pose::at(250.0, -60.0, 85.0));
    assert!((vertical.rx.abs() - 180.0).abs() < 1e-9 && vertical.ry.abs() < 1e-9);
    let p = Pose {
        x: 1.0,
        y: 2.0,
        z: 3.0,
        rx: 5.0,
        ry: -3.0,
        rz: 40.0,
    };
    let q = from_cobotta(&to_cobotta(&p));
    assert!(
        p.distance_mm(&q) < 1e-9 && p.angle_diff_deg(&q) < 1e-9,
        "{q:?}"
    );
}

#[test]
fn a_session_follows_the_documented_sequence_and_tracks_set_points() {
    let (server, profile) = start(FaultPlan::default());
    let t_connect = Instant::now();
    let mut rig = guarded(&profile);
    let connected_in = t_connect.elapsed();
    let home = rig.pose();
    assert!(
        home.distance_mm(&Pose::at(250.0, -60.0, 85.0)) < 1e-6,
        "{home}"
    );
    let target = home.translated_local(10.0, 0.0, -5.0);
    drive(&mut rig, target, 80).unwrap();
    // Let the 8 ms slave cycle deliver the last set-point.
    // Until the slave cycle has delivered the last set-point (bounded: a busy machine is slow).
    let t0 = std::time::Instant::now();
    while rig.pose().distance_mm(&target) >= 0.01 {
        rig.next_sample().unwrap();
        assert!(t0.elapsed().as_secs() < 5, "{}", rig.pose());
    }
    let on_server = server.with_rig(|r| r.pose()).unwrap();
    assert!(on_server.distance_mm(&target) < 0.01);
    // The gripper: position mode, then force mode; busy until the controller says done.
    rig.open_to(16.0, 100.0).unwrap();
    assert!(rig.jaws_busy());
    let t0 = Instant::now();
    while rig.jaws_busy() {
        rig.next_sample().unwrap();
        assert!(t0.elapsed() < Duration::from_secs(3));
    }
    assert!((rig.jaw_width() - 16.0).abs() < 1e-6, "{}", rig.jaw_width());
    rig.grip(0.5, 20.0).unwrap();
    while rig.jaws_busy() {
        rig.next_sample().unwrap();
        assert!(t0.elapsed() < Duration::from_secs(5));
    }
    assert!(rig.jaw_width() < 1e-6);
    let h = rig.link_health();
    assert!(h.frames_ok > 200 && h.frames_malformed == 0, "{h:?}");
    assert!(rig.inner().slave_cycles() > 10);
    let run = t_connect.elapsed().as_secs_f64();
    eprintln!(
        "connect {connected_in:?}; {} slvMove in {run:.2} s = {:.1} ms per slave cycle; {h:?}",
        rig.inner().slave_cycles(),
        run * 1e3 / rig.inner().slave_cycles() as f64
    );
    rig.shutdown().unwrap();
    let log = server.log();
    assert_in_order(
        &log,
        &[
            "Service_Start",
            "Controller_Connect",
            "Controller_GetRobot",
            "Controller_Execute \"ManualResetPreparation\"",
            "Robot_Execute \"TakeArm\"",
            "Robot_Execute \"Motor\"",
            "Robot_Execute \"ExtSpeed\"",
            "Robot_Execute \"CurPos\"",
            "Robot_Execute \"slvChangeMode\"",
            "Robot_Execute \"slvMove\"",
            "Controller_Execute \"HandMoveA\"",
            "Controller_Execute \"HandMoveH\"",
            "Robot_Execute \"slvChangeMode\"",
            "Robot_Execute \"Motor\"",
            "Robot_Execute \"GiveArm\"",
            "Robot_Release",
            "Controller_Disconnect",
            "Service_Stop",
        ],
    );
    assert!(!log.iter().any(|l| l.starts_with("halt")), "{log:#?}");
}

#[test]
fn robot_move_waits_through_keepalives() {
    let (server, profile) = start(FaultPlan::default());
    let c = profile.rig().cobotta.clone().unwrap();
    let mut s = Session::open(
        &c.bcap_addr,
        "localhost",
        Duration::from_millis(300),
        [100.0; 3],
    )
    .unwrap();
    let home = s.hand_pose().unwrap();
    let target = home.translated_local(0.0, 60.0, 0.0);
    // 60 mm at 150 mm/s with 1000 mm/s² ramps = 0.55 s: longer than the 300 ms reply timeout.
    s.move_linear(&target).unwrap();
    assert!(s.client.keepalives >= 5, "{}", s.client.keepalives);
    assert!(s.hand_pose().unwrap().distance_mm(&target) < 1e-6);
    assert!(s.teardown().is_none());
    assert_in_order(&server.log(), &["Robot_Move", "Service_Stop"]);
}

/// Drive until the rig fails; return the error.
fn drive_until_error(rig: &mut dyn Rig) -> RigError {
    let home = rig.pose();
    let t0 = Instant::now();
    let mut k: f64 = 0.0;
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "the fault never surfaced"
        );
        k += 1.0;
        let p = home.translated_local((k * 0.05).min(40.0), 0.0, 0.0);
        if let Err(e) = rig.servo(p).and_then(|_| rig.next_sample().map(|_| ())) {
            return e;
        }
    }
}

fn wait_for(server: &VirtualCobotta, line: &str) {
    let t0 = Instant::now();
    while !server.log().iter().any(|l| l.starts_with(line)) {
        assert!(
            t0.elapsed() < Duration::from_secs(3),
            "{line:?} never logged: {:#?}",
            server.log()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_stalled_controller_times_out_and_its_watchdog_halts_the_arm() {
    let (server, profile) = start(FaultPlan {
        stall_after_slv_moves: Some(15),
        ..FaultPlan::default()
    });
    let mut rig = guarded(&profile);
    let e = drive_until_error(&mut rig);
    assert_eq!(
        e.to_string(),
        "robot: Robot_Execute \"slvMove\": no reply within 500 ms"
    );
    // The client could not reach the controller to halt it; the controller's WDT did.
    wait_for(&server, "halt: watchdog");
    assert!(rig.shutdown().is_err());
    assert!(rig.servo(rig.pose()).is_err());
}

#[test]
fn a_dropped_connection_mid_move_halts_the_arm() {
    let (server, profile) = start(FaultPlan {
        drop_after_slv_moves: Some(15),
        ..FaultPlan::default()
    });
    let mut rig = guarded(&profile);
    let e = drive_until_error(&mut rig);
    assert_eq!(
        e.to_string(),
        "robot: Robot_Execute \"slvMove\": connection lost"
    );
    wait_for(&server, "halt: connection lost");
    let moved = server.with_rig(|r| r.pose()).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(
        server.with_rig(|r| r.pose()).unwrap(),
        moved,
        "still moving"
    );
    let _ = rig.shutdown();
}

#[test]
fn an_error_hresult_halts_and_tears_down_in_order() {
    let (server, profile) = start(FaultPlan {
        fail: Some(("slvMove".into(), 15, E_FAIL)),
        ..FaultPlan::default()
    });
    let mut rig = guarded(&profile);
    let e = drive_until_error(&mut rig);
    assert_eq!(
        e.to_string(),
        "robot: Robot_Execute \"slvMove\" failed: HRESULT 0x80004005"
    );
    rig.shutdown().unwrap();
    let log = server.log();
    assert_in_order(
        &log,
        &[
            "fault: answering Robot_Execute \"slvMove\" with an error",
            "Robot_Halt",
            "halt: Robot_Halt",
            "Robot_Execute \"Motor\"",
            "Robot_Execute \"GiveArm\"",
            "Robot_Release",
            "Controller_Disconnect",
            "Service_Stop",
        ],
    );
}

#[test]
fn an_error_during_connect_tears_down_what_was_opened() {
    let (server, profile) = start(FaultPlan {
        fail: Some(("\"Motor\"".into(), 1, E_FAIL)),
        ..FaultPlan::default()
    });
    let e = CobottaRig::connect(&profile).err().unwrap();
    assert_eq!(
        e.to_string(),
        "Robot_Execute \"Motor\" failed: HRESULT 0x80004005"
    );
    assert_in_order(
        &server.log(),
        &[
            "Robot_Execute \"TakeArm\"",
            "Robot_Execute \"Motor\"",
            "Robot_Execute \"GiveArm\"",
            "Robot_Release",
            "Service_Stop",
        ],
    );
}

#[test]
fn a_stop_request_halts_at_once() {
    let (server, profile) = start(FaultPlan::default());
    let mut rig = connect(&profile);
    let stop = rig.stop_handle();
    let to = rig.pose().translated_local(2.0, 0.0, 0.0);
    drive(&mut rig, to, 10).unwrap();
    stop.store(true, Ordering::Relaxed);
    wait_for(&server, "halt: Robot_Halt");
    assert_eq!(rig.next_sample().unwrap_err(), RigError::Stopped);
    rig.shutdown().unwrap();
    assert_in_order(&server.log(), &["Robot_Halt", "Service_Stop"]);
}

#[test]
fn the_robot_thread_halts_when_nobody_reads_the_sensors_while_moving() {
    // The profile's 20 ms watchdog: the backstop fires after 100 ms without a consumed sample.
    let (server, profile) = start(FaultPlan::default());
    let mut rig = CobottaRig::connect(&profile).unwrap();
    // Unguarded, a far set-point (the kinematic arm needs 0.27 s at 300 mm/s); then the caller
    // hangs and reads no samples.
    let far = rig.pose().translated_local(80.0, 0.0, 0.0);
    rig.servo(far).unwrap();
    wait_for(&server, "halt: Robot_Halt");
    let e = rig.next_sample().unwrap_err();
    assert!(e.to_string().contains("sensor watchdog"), "{e}");
    rig.shutdown().unwrap();
}

#[test]
fn robot_move_pose_strings_round_trip() {
    use ffpick::hw::cobotta::move_string;
    use ffpick::hw::virtual_cobotta::parse_move;
    let p = Pose {
        x: 250.0,
        y: -60.5,
        z: 85.25,
        rx: 180.0,
        ry: 0.0,
        rz: -12.5,
    };
    let s = move_string(&p, 5);
    assert_eq!(s, "@P P(250.000,-60.500,85.250,180.000,0.000,-12.500,5)");
    assert_eq!(parse_move(&s), Some(p));
    for bad in [
        "",
        "@P P(1,2)",
        "P(1,2,3,4,5,nan,5)",
        "@P J(1,2,3,4,5,6)",
        "@P P(1,2,3,4,5,6",
    ] {
        assert_eq!(parse_move(bad), None, "{bad}");
    }
}

#[test]
fn a_halt_stops_the_arm_and_the_rig_stays_usable() {
    let (server, profile) = start(FaultPlan::default());
    let mut rig = guarded(&profile);
    let home = rig.pose();
    drive(&mut rig, home.translated_local(3.0, 0.0, 0.0), 20).unwrap();
    rig.halt().unwrap();
    wait_for(&server, "halt: Robot_Halt");
    let back = home.translated_local(0.0, 2.0, 0.0);
    drive(&mut rig, back, 20).unwrap();
    let t0 = Instant::now();
    while rig.pose().distance_mm(&back) >= 0.01 {
        rig.next_sample().unwrap();
        assert!(t0.elapsed().as_secs() < 5, "{}", rig.pose());
    }
    rig.shutdown().unwrap();
    assert_in_order(
        &server.log(),
        &[
            "Robot_Halt",
            "Robot_Execute \"slvChangeMode\"",
            "Robot_Execute \"slvMove\"",
            "Service_Stop",
        ],
    );
}

#[test]
fn missing_sensor_ports_fail_before_the_arm_is_touched() {
    let (server, profile) = start(FaultPlan::default());
    let p = profile
        .edited(|raw| {
            raw.rig.cobotta.as_mut().unwrap().sensor_ports =
                ["/nonexistent/tk01-1".into(), "/nonexistent/tk01-2".into()];
        })
        .unwrap();
    let e = CobottaRig::connect(&p).err().unwrap().to_string();
    assert!(
        e.starts_with("sensor: open /nonexistent/tk01-1") && e.contains("ffpick sim-cobotta"),
        "{e}"
    );
    assert!(server.log().is_empty(), "{:?}", server.log());
}
