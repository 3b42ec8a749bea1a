//! The b-CAP client against scripted servers on loopback: keep-alives, stale replies, serial
//! wrap, error HRESULTs, a stalled server, a dropped connection, garbage.

use ffpick::hw::bcap::codec::{Packet, Variant};
use ffpick::hw::bcap::wire::read_packet;
use ffpick::hw::bcap::{BcapClient, BcapError, Func, S_EXECUTING};
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Serve one connection with `script`, which sees each request and writes whatever it likes.
fn server(script: impl FnOnce(&mut TcpStream) + Send + 'static) -> (String, JoinHandle<()>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let h = std::thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        script(&mut s);
    });
    (addr, h)
}

fn send(s: &mut TcpStream, serial: u16, id: i32, args: Vec<Variant>) {
    s.write_all(&Packet::new(serial, id, args).encode())
        .unwrap();
}

const T: Duration = Duration::from_millis(300);

#[test]
fn keepalives_are_waited_through() {
    let (addr, h) = server(|s| {
        let req = read_packet(s).unwrap();
        assert_eq!(req.id, Func::RobotMove.id());
        for _ in 0..3 {
            send(s, req.serial, S_EXECUTING, vec![]);
            std::thread::sleep(Duration::from_millis(150));
        }
        send(s, req.serial, 0, vec![Variant::I4(42)]);
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    // 3 × 150 ms of keep-alives is longer than one 300 ms timeout: keep-alives extend the wait.
    let r = c.call(Func::RobotMove, "", vec![]).unwrap();
    assert_eq!(r, vec![Variant::I4(42)]);
    assert_eq!(c.keepalives, 3);
    h.join().unwrap();
}

#[test]
fn a_reply_with_another_serial_is_a_protocol_error() {
    let (addr, h) = server(|s| {
        let req = read_packet(s).unwrap();
        send(s, req.serial.wrapping_add(7), 0, vec![]);
        // Then the right answer, which must not be waited for or taken.
        send(s, req.serial, 0, vec![]);
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    let e = c
        .call(Func::RobotExecute, "\"slvMove\"", vec![])
        .unwrap_err();
    assert!(matches!(e, BcapError::Protocol { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "Robot_Execute \"slvMove\": reply carries serial 8 but the request was 1"
    );
    assert!(e.link_dead());
    h.join().unwrap();
}

/// Generous bound for "within about the deadline" on a loaded 2-core machine.
const SLACK: Duration = Duration::from_secs(3);

#[test]
fn a_keepalive_flood_ends_at_the_cap() {
    let (addr, h) = server(|s| {
        let req = read_packet(s).unwrap();
        // Bounded: 400 × 20 ms = 8 s of keep-alives, far past the 1 s cap; stops once the client
        // has gone.
        for _ in 0..400 {
            if s.write_all(&Packet::new(req.serial, S_EXECUTING, vec![]).encode())
                .is_err()
            {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    });
    let mut c = BcapClient::connect_capped(&addr, T, Duration::from_millis(1000)).unwrap();
    let t0 = Instant::now();
    let e = c.call(Func::RobotMove, "", vec![]).unwrap_err();
    let took = t0.elapsed();
    assert!(matches!(e, BcapError::KeepaliveCap { ms: 1000, .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "Robot_Move: still executing after 1000 ms of keep-alives (the cap)"
    );
    assert!(e.link_dead());
    assert!(
        took >= Duration::from_millis(1000) && took < SLACK,
        "{took:?}"
    );
    drop(c);
    h.join().unwrap();
}

#[test]
fn trickled_bytes_do_not_stretch_the_deadline() {
    let (addr, h) = server(|s| {
        let req = read_packet(s).unwrap();
        // A valid reply, one byte per 100 ms: each read sees data well inside the 300 ms
        // timeout, the whole packet would take seconds.
        for b in Packet::new(req.serial, 0, vec![Variant::bstr("late")]).encode() {
            if s.write_all(&[b]).is_err() {
                return;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    let t0 = Instant::now();
    let e = c.call(Func::ServiceStart, "", vec![]).unwrap_err();
    let took = t0.elapsed();
    assert_eq!(e.to_string(), "Service_Start: no reply within 300 ms");
    assert!(took < SLACK, "{took:?}");
    drop(c);
    h.join().unwrap();
}

#[test]
fn a_watch_sees_a_call_overrun_and_cuts_it() {
    let (addr, h) = server(|s| {
        let _ = read_packet(s).unwrap();
        // Never answer; wait (bounded) for the client to go.
        let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
        let _ = read_packet(s);
    });
    let mut c = BcapClient::connect(&addr, Duration::from_millis(2000)).unwrap();
    let watch = c.watch();
    assert!(watch.busy_for().is_none() && watch.overdue().is_none());
    let cutter = std::thread::spawn(move || {
        // Bounded poll: the call is seen in flight, then cut from this thread.
        for _ in 0..200 {
            if watch.busy_for().is_some() {
                watch.cut();
                return true;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        false
    });
    let t0 = Instant::now();
    let e = c
        .call(Func::RobotExecute, "\"slvMove\"", vec![])
        .unwrap_err();
    assert!(cutter.join().unwrap());
    assert!(matches!(e, BcapError::Closed { .. }), "{e}");
    // Cut well before the 2 s deadline (slack for a loaded machine).
    assert!(
        t0.elapsed() < Duration::from_millis(1500),
        "{:?}",
        t0.elapsed()
    );
    h.join().unwrap();
}

#[test]
fn serial_numbers_start_at_one_and_wrap_skipping_zero() {
    let (addr, h) = server(|s| {
        let mut seen = Vec::new();
        for _ in 0..4 {
            let req = read_packet(s).unwrap();
            seen.push(req.serial);
            send(s, req.serial, 0, vec![]);
        }
        assert_eq!(seen, vec![1, 65534, 65535, 1]);
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    c.call(Func::ServiceStart, "", vec![Variant::bstr("")])
        .unwrap();
    c.set_next_serial(65534);
    for _ in 0..3 {
        c.call(Func::ServiceStop, "", vec![]).unwrap();
    }
    h.join().unwrap();
}

#[test]
fn an_error_hresult_is_a_typed_error_naming_the_call() {
    let (addr, h) = server(|s| {
        let req = read_packet(s).unwrap();
        send(s, req.serial, 0x8007_0057u32 as i32, vec![]);
        // The connection stays usable after a refused call.
        let req = read_packet(s).unwrap();
        send(s, req.serial, 0, vec![]);
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    let e = c
        .call(
            Func::RobotExecute,
            "\"Motor\"",
            vec![Variant::bstr("Motor")],
        )
        .unwrap_err();
    assert_eq!(e.hresult(), Some(0x8007_0057u32 as i32));
    assert_eq!(
        e.to_string(),
        "Robot_Execute \"Motor\" failed: HRESULT 0x80070057"
    );
    assert!(!e.link_dead());
    c.call(Func::ServiceStop, "", vec![]).unwrap();
    h.join().unwrap();
}

#[test]
fn a_stalled_server_times_out_and_the_link_is_then_refused() {
    let (addr, h) = server(|s| {
        let _ = read_packet(s).unwrap();
        std::thread::sleep(Duration::from_millis(600));
    });
    let mut c = BcapClient::connect(&addr, Duration::from_millis(100)).unwrap();
    let e = c
        .call(Func::RobotExecute, "\"slvMove\"", vec![])
        .unwrap_err();
    assert!(matches!(e, BcapError::Timeout { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "Robot_Execute \"slvMove\": no reply within 100 ms"
    );
    assert!(e.link_dead());
    // Out of sync now: fail fast instead of reading someone else's reply.
    let e = c.call(Func::RobotHalt, "", vec![]).unwrap_err();
    assert!(e.to_string().contains("unusable"), "{e}");
    h.join().unwrap();
}

#[test]
fn a_dropped_connection_is_reported_as_lost() {
    let (addr, h) = server(|s| {
        let _ = read_packet(s).unwrap();
        s.shutdown(std::net::Shutdown::Both).unwrap();
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    let e = c.call(Func::RobotMove, "", vec![]).unwrap_err();
    assert_eq!(e.to_string(), "Robot_Move: connection lost");
    h.join().unwrap();
}

#[test]
fn a_garbage_reply_is_a_protocol_error() {
    let (addr, h) = server(|s| {
        let _ = read_packet(s).unwrap();
        s.write_all(b"HTTP/1.1 400 Bad Request\r\n\r\n").unwrap();
    });
    let mut c = BcapClient::connect(&addr, T).unwrap();
    let e = c.call(Func::ServiceStart, "", vec![]).unwrap_err();
    assert!(e.to_string().contains("bad start byte 0x48"), "{e}");
    h.join().unwrap();
}

#[test]
fn nobody_listening_is_a_connect_error() {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    drop(l);
    let e = BcapClient::connect(&addr, T).err().unwrap();
    assert!(
        e.to_string().starts_with("b-CAP connect to 127.0.0.1:"),
        "{e}"
    );
}
