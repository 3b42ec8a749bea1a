//! The virtual COBOTTA as a server must behave like the controller under hostile or sloppy
//! clients: a bounded log, no client blocking another or the shutdown, packets split by a pause
//! still read, a second client refused the arm, and Robot_Move answering an error when it cannot
//! be carried out. Time bounds are generous (3 s) for a loaded 2-core machine.

use ffpick::hw::bcap::codec::{Packet, Variant};
use ffpick::hw::bcap::wire::read_packet;
use ffpick::hw::bcap::{BcapClient, E_INVALID_STATE, E_INVALIDARG, Func};
use ffpick::hw::cobotta::Session;
use ffpick::hw::virtual_cobotta::{LOG_KEPT, LOG_LINE_CHARS, Options, VirtualCobotta};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rigs::{Backing, open_backing};
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

const T: Duration = Duration::from_millis(1000);
const SLACK: Duration = Duration::from_secs(3);

fn start() -> (VirtualCobotta, Profile) {
    let p = Profile::load("profiles/m6-cobotta.toml").unwrap();
    let server = VirtualCobotta::start(
        TcpListener::bind("127.0.0.1:0").unwrap(),
        open_backing(&p, Backing::Kinematic).unwrap(),
        p.period_s(),
        Options::default(),
    )
    .unwrap();
    (server, p)
}

#[test]
fn the_log_is_bounded_in_lines_and_line_length() {
    let (server, _) = start();
    let addr = server.addr().to_string();
    let mut c = BcapClient::connect(&addr, T).unwrap();
    // Junk commands of half a megabyte on the wire (UTF-16): each is refused and logged cut short.
    let junk = "x".repeat(256 << 10);
    for _ in 0..40 {
        let e = c
            .call(
                Func::RobotExecute,
                "junk",
                vec![Variant::I4(2), Variant::bstr(&junk), Variant::Empty],
            )
            .unwrap_err();
        assert_eq!(e.hresult(), Some(E_INVALIDARG), "{e}");
    }
    // More lines than are kept.
    for _ in 0..LOG_KEPT + 500 {
        c.call(Func::ServiceStart, "", vec![Variant::bstr("")])
            .unwrap();
    }
    let log = server.log();
    assert_eq!(log.len(), LOG_KEPT);
    let bytes: usize = log.iter().map(|l| l.len()).sum();
    assert!(
        log.iter()
            .all(|l| l.len() <= LOG_LINE_CHARS + '…'.len_utf8()),
        "a line is longer than {LOG_LINE_CHARS}"
    );
    assert!(bytes <= LOG_KEPT * (LOG_LINE_CHARS + 3), "{bytes} bytes");
}

#[test]
fn an_idle_or_non_reading_client_blocks_neither_others_nor_the_shutdown() {
    let (mut server, _) = start();
    let addr = server.addr().to_string();
    // One client that never sends, one that sends and never reads.
    let _idle = TcpStream::connect(&addr).unwrap();
    let mut deaf = TcpStream::connect(&addr).unwrap();
    let ping = Packet::new(1, Func::ServiceStart.id(), vec![Variant::bstr("")]).encode();
    deaf.set_write_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    // Bounded: stops when the server stops reading (its replies fill both buffers).
    for _ in 0..20_000 {
        if deaf.write_all(&ping).is_err() {
            break;
        }
    }
    let t0 = Instant::now();
    let mut c = BcapClient::connect(&addr, T).unwrap();
    c.call(Func::ServiceStart, "", vec![Variant::bstr("")])
        .unwrap();
    assert!(t0.elapsed() < SLACK, "{:?}", t0.elapsed());
    let t0 = Instant::now();
    server.shutdown();
    assert!(t0.elapsed() < SLACK, "shutdown took {:?}", t0.elapsed());
}

#[test]
fn a_packet_split_by_a_pause_is_still_read() {
    let (server, _) = start();
    let mut s = TcpStream::connect(server.addr()).unwrap();
    s.set_read_timeout(Some(SLACK)).unwrap();
    let bytes = Packet::new(7, Func::ServiceStart.id(), vec![Variant::bstr("")]).encode();
    let (a, b) = bytes.split_at(bytes.len() / 2);
    s.write_all(a).unwrap();
    // Longer than the server's 50 ms read timeout.
    std::thread::sleep(Duration::from_millis(200));
    s.write_all(b).unwrap();
    let reply = read_packet(&mut s).unwrap();
    assert_eq!((reply.serial, reply.id), (7, 0));
}

#[test]
fn a_second_client_is_refused_the_arm_but_may_halt_it() {
    let (server, _) = start();
    let addr = server.addr().to_string();
    let mut owner = Session::open(&addr, "localhost", T, [100.0; 3]).unwrap();
    let mut other = BcapClient::connect(&addr, T).unwrap();
    other
        .call(Func::ServiceStart, "", vec![Variant::bstr("")])
        .unwrap();
    let e = other
        .call(
            Func::RobotExecute,
            "\"TakeArm\"",
            vec![Variant::I4(2), Variant::bstr("TakeArm"), Variant::Empty],
        )
        .unwrap_err();
    assert_eq!(e.hresult(), Some(E_INVALID_STATE), "{e}");
    assert!(
        server
            .log()
            .iter()
            .any(|l| l == "refused Robot_Execute \"TakeArm\": the arm is held by another client"),
        "{:#?}",
        server.log()
    );
    other
        .call(Func::RobotHalt, "", vec![Variant::I4(2), Variant::bstr("")])
        .unwrap();
    assert!(server.log().iter().any(|l| l == "halt: Robot_Halt"));
    assert!(owner.teardown().is_none());
}

#[test]
fn robot_move_out_of_reach_or_refused_by_the_arm_answers_an_error() {
    let (server, p) = start();
    let addr = server.addr().to_string();
    let mut s = Session::open(&addr, "localhost", T, [100.0; 3]).unwrap();
    let home = s.hand_pose().unwrap();
    let t0 = Instant::now();
    let e = s.move_linear(&Pose { x: 1e300, ..home }).unwrap_err();
    assert_eq!(e.hresult(), Some(E_INVALIDARG), "{e}");
    assert!(t0.elapsed() < SLACK);
    // In reach but above the workspace box: the (guarded) arm refuses it mid-move.
    let above = Pose {
        z: p.safety().workspace_max_mm[2] + 30.0,
        ..home
    };
    let e = s.move_linear(&above).unwrap_err();
    assert!(e.hresult().is_some_and(|h| h < 0), "{e}");
    assert!(
        server
            .log()
            .iter()
            .any(|l| l.starts_with("halt: backing rig refused the set-point")),
        "{:#?}",
        server.log()
    );
    let _ = s.teardown();
}
