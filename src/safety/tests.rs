use super::*;
use crate::motion::{move_linear, move_linear_until};

/// An arm that jumps to each set-point; samples every 5 ms unless told otherwise.
struct TestRig {
    pose: Pose,
    commanded: Vec<Pose>,
    seq: u64,
    t: f64,
    /// Extra delay before the sample with this sequence number, s.
    late: Option<(u64, f64)>,
    /// Repeat the previous sample instead of producing this one.
    repeat: Option<u64>,
    fail: Option<u64>,
    halts: u32,
}

impl TestRig {
    fn new() -> TestRig {
        TestRig {
            pose: Pose::at(200.0, 0.0, 100.0),
            commanded: Vec::new(),
            seq: 0,
            t: 0.0,
            late: None,
            repeat: None,
            fail: None,
            halts: 0,
        }
    }
}

impl SensorStream for TestRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        if self.fail == Some(self.seq) {
            return Err(RigError::Sensor("link died".into()));
        }
        if self.repeat == Some(self.seq) {
            self.repeat = None;
            return Ok(Sample {
                seq: self.seq - 1,
                t: self.t,
                ..Sample::default()
            });
        }
        self.t += 0.005;
        if let Some((seq, extra)) = self.late
            && seq == self.seq
        {
            self.t += extra;
        }
        let s = Sample {
            seq: self.seq,
            t: self.t,
            ..Sample::default()
        };
        self.seq += 1;
        Ok(s)
    }
}
impl Arm for TestRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.pose = target;
        self.commanded.push(target);
        Ok(())
    }
    fn pose(&self) -> Pose {
        self.pose
    }
    fn halt(&mut self) -> Result<(), RigError> {
        self.halts += 1;
        Ok(())
    }
}
impl Gripper for TestRig {
    fn open_to(&mut self, _: f64, _: f64) -> Result<(), RigError> {
        Ok(())
    }
    fn grip(&mut self, _: f64, _: f64) -> Result<(), RigError> {
        Ok(())
    }
    fn jaw_width(&self) -> f64 {
        0.0
    }
    fn jaws_busy(&self) -> bool {
        false
    }
}
impl Rig for TestRig {
    fn describe(&self) -> String {
        "test".into()
    }
}

fn limits() -> Limits {
    Limits {
        workspace_min_mm: [100.0, -100.0, 0.0],
        workspace_max_mm: [300.0, 100.0, 200.0],
        max_speed_mm_s: 300.0,
        max_accel_mm_s2: 5000.0,
        watchdog_ms: 20.0,
        period_s: 0.005,
    }
}

#[test]
fn set_points_outside_the_box_are_refused_and_never_forwarded() {
    let mut g = Guarded::with_limits(TestRig::new(), limits());
    for bad in [
        Pose::at(99.0, 0.0, 100.0),
        Pose::at(200.0, 100.5, 100.0),
        Pose::at(200.0, 0.0, -1.0),
        Pose::at(f64::NAN, 0.0, 100.0),
        Pose {
            rz: f64::INFINITY,
            ..Pose::at(200.0, 0.0, 100.0)
        },
    ] {
        let e = g.servo(bad).unwrap_err();
        assert!(matches!(e, RigError::Refused(_)), "{e}");
    }
    assert_eq!(g.stats.refused, 5);
    assert!(g.inner().commanded.is_empty());
    // The box edge itself is inside.
    g.servo(Pose::at(200.0, 100.0, 100.0)).unwrap();
}

#[test]
fn a_far_set_point_is_approached_within_speed_and_acceleration() {
    let lim = limits();
    let mut g = Guarded::with_limits(TestRig::new(), lim.clone());
    let start = g.pose();
    let target = start.translated_local(50.0, 0.0, 0.0);
    g.servo(target).unwrap();
    for _ in 0..200 {
        g.next_sample().unwrap();
    }
    let c = &g.inner().commanded;
    let mut prev = start;
    let mut prev_v = 0.0;
    for p in c {
        let v = prev.step_mm(p) / lim.period_s;
        assert!(v <= lim.max_speed_mm_s + 1e-6, "{v}");
        assert!(v - prev_v <= lim.max_accel_mm_s2 * lim.period_s + 1e-6);
        prev = *p;
        prev_v = v;
    }
    assert_eq!(*c.last().unwrap(), target);
    // 50 mm: 60 ms ramp to 300 mm/s (9 mm), then cruise — about 36 cycles, not 1.
    let cycles = c.iter().position(|p| *p == target).unwrap();
    assert!((30..45).contains(&cycles), "{cycles}");
    assert!(g.stats.limited_cycles > 25);
}

#[test]
fn the_move_and_stop_trajectory_passes_unchanged() {
    // 240 mm/s, 2400 mm/s² is inside 300 mm/s, 5000 mm/s²: the guard must not distort it.
    let mut g = Guarded::with_limits(TestRig::new(), limits());
    let from = g.pose();
    let to = from.translated_local(-100.0, 0.0, 0.0);
    move_linear(&mut g, from, to, 240.0, 2400.0, 0.005, &mut |_| {}).unwrap();
    assert_eq!(g.stats.limited_cycles, 0);
    assert_eq!(*g.inner().commanded.last().unwrap(), to);
}

#[test]
fn a_late_sample_while_moving_halts_and_latches() {
    let mut r = TestRig::new();
    r.late = Some((10, 0.021));
    let mut g = Guarded::with_limits(r, limits());
    let from = g.pose();
    let e = move_linear(
        &mut g,
        from,
        from.translated_local(30.0, 0.0, 0.0),
        100.0,
        1000.0,
        0.005,
        &mut |_| {},
    )
    .unwrap_err();
    assert!(
        matches!(e, RigError::Watchdog(ms) if (ms - 26.0).abs() < 1e-6),
        "{e}"
    );
    assert_eq!(g.inner().halts, 1);
    assert_eq!(g.stats.watchdog_halts, 1);
    // Latched: nothing moves until the next task, and every call says why.
    assert_eq!(g.servo(from), Err(e.clone()));
    assert_eq!(g.next_sample().map(|s| s.seq), Err(e.clone()));
    assert_eq!(g.open_to(10.0, 10.0), Err(e));
    g.begin_task(2).unwrap();
    g.servo(from).unwrap();
    g.next_sample().unwrap();
}

#[test]
fn a_late_sample_while_still_is_fine() {
    let mut r = TestRig::new();
    r.late = Some((3, 0.5));
    let mut g = Guarded::with_limits(r, limits());
    let here = g.pose();
    g.servo(here).unwrap();
    for _ in 0..6 {
        g.next_sample().unwrap();
    }
    assert_eq!(g.inner().halts, 0);
}

#[test]
fn a_repeated_sample_while_moving_is_not_fresh() {
    let mut r = TestRig::new();
    r.repeat = Some(5);
    let mut g = Guarded::with_limits(r, limits());
    let target = g.pose().translated_local(0.0, 20.0, 0.0);
    g.servo(target).unwrap();
    let mut err = None;
    for _ in 0..10 {
        if let Err(e) = g.next_sample() {
            err = Some(e);
            break;
        }
    }
    // The repeat carries the previous sample's time: a gap of 0 ms, stale all the same.
    assert_eq!(err, Some(RigError::Watchdog(0.0)));
    assert_eq!(g.inner().halts, 1);
}

#[test]
fn a_sensor_error_while_moving_halts() {
    let mut r = TestRig::new();
    r.fail = Some(4);
    let mut g = Guarded::with_limits(r, limits());
    let target = g.pose().translated_local(0.0, 20.0, 0.0);
    g.servo(target).unwrap();
    let e = (0..10).find_map(|_| g.next_sample().err()).unwrap();
    assert_eq!(e, RigError::Sensor("link died".into()));
    assert_eq!((g.inner().halts, g.stats.error_halts), (1, 1));
}

#[test]
fn a_move_cut_short_brakes_at_its_acceleration_and_ends_where_it_halts() {
    let (v, a, dt) = (100.0, 2000.0, 0.005);
    let from = Pose::at(200.0, 0.0, 100.0);
    let to = Pose { z: 130.0, ..from };
    let mut whole = TestRig::new();
    move_linear(&mut whole, from, to, v, a, dt, &mut |_| {}).unwrap();

    let mut cut = TestRig::new();
    let mut n = 0;
    let (end, stopped) = move_linear_until(&mut cut, from, to, v, a, dt, &mut |_, _| {
        n += 1;
        n == 40
    })
    .unwrap();
    assert!(stopped);
    let z: Vec<f64> = cut.commanded.iter().map(|p| p.z).collect();
    // The same path as the whole move up to the stop, then braking: at cruise speed
    // (0.5 mm per cycle) it takes v / (a·dt) = 10 cycles more.
    assert_eq!(
        z[..40],
        whole.commanded.iter().map(|p| p.z).collect::<Vec<_>>()[..40]
    );
    assert_eq!(z.len(), 50);
    let steps: Vec<f64> = z.windows(2).map(|w| w[1] - w[0]).collect();
    for w in steps[39..].windows(2) {
        assert!(
            w[1] <= w[0] + 1e-12 && w[0] - w[1] <= a * dt * dt + 1e-9,
            "{steps:?}"
        );
    }
    assert_eq!(*steps.last().unwrap(), 0.0);
    assert_eq!(end, *cut.commanded.last().unwrap());
    // 100 + 2.5 (ramp) + 30 · 0.5 (cruise) + (90 + 80 + … + 10) mm/s · 5 ms (braking).
    assert!((end.z - 119.75).abs() < 1e-9, "{}", end.z);

    // A stop that never fires is the plain move.
    let mut never = TestRig::new();
    let (end, stopped) =
        move_linear_until(&mut never, from, to, v, a, dt, &mut |_, _| false).unwrap();
    assert!(!stopped);
    assert_eq!(end, to);
    assert_eq!(never.commanded, whole.commanded);
}
