//! The TK-01 serial driver on pseudo-terminal pairs: good, corrupted, truncated, out-of-range,
//! missing and late frames. Every frame is written before the sample that should see it is
//! requested, so the counts are exact.

use ffpick::hw::pty::Pty;
use ffpick::hw::tk01::{FrameError, LineFramer, Tk01Stream, format_frame, parse_frame};
use ffpick::profile::Profile;
use ffpick::sensor::{FingerReading, Tk01};
use std::time::{Duration, Instant};

fn tk() -> Tk01 {
    let p = Profile::load("profiles/m6-cobotta.toml").unwrap();
    Tk01::new(p.sensor())
}

fn r(t1: f64, t2: f64, d: f64) -> FingerReading {
    FingerReading { t1, t2, d }
}

#[test]
fn frames_parse_and_bad_ones_are_classified() {
    let tk = tk();
    assert_eq!(parse_frame(b"1.2,-0.3,0.75", &tk), Ok(r(1.2, -0.3, 0.75)));
    assert_eq!(parse_frame(b" 0.0, 4.0 ,2.0\r", &tk), Ok(r(0.0, 4.0, 2.0)));
    for bad in [
        &b""[..],
        b"1.2,0.3",
        b"1.2,0.3,",
        b"1.2,0.3,0.5,9",
        b"1.2;0.3;0.5",
        b"nan,0,0.5",
        b"inf,0,0.5",
        b"1.2,0x3,0.5",
        b"\xff\xfe,0,0.5",
    ] {
        assert!(
            matches!(parse_frame(bad, &tk), Err(FrameError::Malformed(_))),
            "{bad:?}"
        );
    }
    for far in [&b"4.5,0,0.5"[..], b"0,-9,0.5", b"0,0,0.05", b"0,0,2.5"] {
        assert!(
            matches!(parse_frame(far, &tk), Err(FrameError::OutOfRange(_))),
            "{far:?}"
        );
    }
    // Saturation bits follow the CHANNELS order (t11, t12, t21, t22, d1, d2).
    use ffpick::hw::tk01::saturation_mask;
    assert_eq!(
        saturation_mask(&tk, &[r(4.0, 0.0, 2.0), r(0.0, -4.0, 0.15)]),
        0b111001
    );
    assert_eq!(
        saturation_mask(&tk, &[r(3.9, 0.0, 0.3), r(0.0, 0.0, 1.0)]),
        0
    );
    // What the virtual COBOTTA writes is what the driver reads.
    let x = r(-3.9, 0.1, 1.23);
    let line = format_frame(&x);
    assert_eq!(parse_frame(line.trim_end().as_bytes(), &tk), Ok(x));
}

#[test]
fn the_framer_skips_the_partial_first_line_and_flags_overlong_ones() {
    let mut f = LineFramer::new();
    let mut got = Vec::new();
    f.push(b".5\n1,2,3\n", |l| got.push(l));
    f.push(&[b'7'; 100], |l| got.push(l));
    f.push(b"\n4,5", |l| got.push(l));
    f.push(b",6\n", |l| got.push(l));
    use ffpick::hw::tk01::Line;
    assert_eq!(
        got,
        vec![
            Line::Frame(b"1,2,3".to_vec()),
            Line::TooLong,
            Line::Frame(b"4,5,6".to_vec())
        ]
    );
}

struct Rig2 {
    ptys: [Pty; 2],
    stream: Tk01Stream,
}

fn open() -> Rig2 {
    let ptys = [Pty::open().unwrap(), Pty::open().unwrap()];
    let ports = [
        ptys[0].path.display().to_string(),
        ptys[1].path.display().to_string(),
    ];
    let stream = Tk01Stream::open_ports(
        &ports,
        115_200,
        &tk(),
        Instant::now(),
        Duration::from_millis(300),
    )
    .unwrap();
    let mut rig = Rig2 { ptys, stream };
    // Sync both framers (the first partial line is always skipped).
    rig.both(b"\n", b"\n");
    rig
}

impl Rig2 {
    /// Wait (bounded) until the readers have taken `n` good frames in all.
    fn wait_ok(&self, n: u64) {
        let t0 = Instant::now();
        while self.stream.health().frames_ok < n {
            assert!(
                t0.elapsed() < Duration::from_secs(5),
                "frames never arrived"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    fn both(&mut self, a: &[u8], b: &[u8]) {
        self.ptys[0].send(a);
        self.ptys[1].send(b);
    }
    fn good(&mut self, k: u32) {
        let a = format_frame(&r(0.1 * k as f64, 0.0, 0.5));
        let b = format_frame(&r(-0.1 * k as f64, 0.0, 0.6));
        self.both(a.as_bytes(), b.as_bytes());
    }
}

#[test]
fn corrupted_truncated_and_out_of_range_frames_are_counted_and_dropped() {
    let mut rig = open();
    rig.good(1);
    let s = rig.stream.next_sample().unwrap();
    assert_eq!((s.seq, s.fingers[0].t1, s.fingers[1].t1), (0, 0.1, -0.1));
    // Finger 1: corrupted, truncated (joined with the next by a lost newline), binary junk,
    // out of range; finger 2: an over-long line. Then a good pair.
    rig.ptys[0].send(b"0.3,zz,0.5\n");
    rig.ptys[0].send(b"0.3,0.1,0.51.2,0.1,0.5\n");
    rig.ptys[0].send(b"\x00\x01\x02\xff\n");
    rig.ptys[0].send(b"7.5,0,0.5\n");
    rig.ptys[1].send(format!("{}\n", "1".repeat(200)).as_bytes());
    rig.good(2);
    let s = rig.stream.next_sample().unwrap();
    assert_eq!((s.seq, s.fingers[0].t1, s.fingers[1].t1), (1, 0.2, -0.2));
    let h = rig.stream.health();
    assert_eq!(h.frames_ok, 4);
    assert_eq!(h.frames_malformed, 4);
    assert_eq!(h.frames_out_of_range, 1);
    assert_eq!(h.frames_dropped, 0);
}

#[test]
fn a_missing_frame_costs_one_sample_and_is_counted_as_dropped() {
    let mut rig = open();
    rig.good(1);
    rig.stream.next_sample().unwrap();
    // Finger 2 misses frame 2: finger 1's frame 2 is overwritten by frame 3 before a pair forms.
    rig.ptys[0].send(format_frame(&r(0.2, 0.0, 0.5)).as_bytes());
    rig.ptys[0].send(format_frame(&r(0.3, 0.0, 0.5)).as_bytes());
    rig.wait_ok(4);
    rig.ptys[1].send(format_frame(&r(-0.3, 0.0, 0.6)).as_bytes());
    let s = rig.stream.next_sample().unwrap();
    assert_eq!((s.seq, s.fingers[0].t1, s.fingers[1].t1), (1, 0.3, -0.3));
    let h = rig.stream.health();
    assert_eq!((h.frames_ok, h.frames_dropped), (5, 1));
}

#[test]
fn late_frames_show_in_the_timestamps_and_a_dead_link_is_an_error() {
    let mut rig = open();
    rig.good(1);
    let a = rig.stream.next_sample().unwrap();
    std::thread::sleep(Duration::from_millis(40));
    rig.good(2);
    let b = rig.stream.next_sample().unwrap();
    let gap_ms = (b.t - a.t) * 1e3;
    assert!(gap_ms >= 40.0, "{gap_ms}");
    assert_eq!(rig.stream.health().missed_cycles, 1);
    // Only finger 1 keeps talking: the stream names the silent finger.
    rig.ptys[0].send(format_frame(&r(0.0, 0.0, 0.5)).as_bytes());
    let e = rig.stream.next_sample().unwrap_err();
    assert_eq!(
        e.to_string(),
        "sensor link: no TK-01 frame from finger 2 for 300 ms"
    );
}

#[test]
fn a_missing_port_is_a_clear_error() {
    let e = Tk01Stream::open_ports(
        &["/nonexistent/tk01-a".into(), "/nonexistent/tk01-b".into()],
        115_200,
        &tk(),
        Instant::now(),
        Duration::from_millis(100),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("open /nonexistent/tk01-a"), "{e}");
}
