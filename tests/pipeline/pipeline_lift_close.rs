//! The close and the check lift on the pile test rig: a close waits only so long for a tip that
//! slid off the pile, a close on air spreads the tips and closes once more when the profile says
//! so, and the check lift is slow only while it draws the bolt out of the pile.

use crate::common::phases::PhaseLog;
use crate::common::pile_rig::{PileRig, small_campaign};
use ffpick::pipeline::{AttemptOutcome, Phase};
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Gripper, Rig, RigError, SensorStream};
use ffpick::sensor::Sample;

/// The pile rig whose first fingertip reads unloaded (no press, no side load) from each grip
/// command until the jaws reopen: it slid off into a hole the feedback never reaches.
struct OverAHole {
    rig: PileRig,
    gripping: bool,
    rest_mm: f64,
}
impl SensorStream for OverAHole {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        let mut s = self.rig.next_sample()?;
        if self.gripping {
            s.fingers[0].d = self.rest_mm;
            s.fingers[0].t1 = 0.0;
        }
        Ok(s)
    }
    ffpick::forward_rig!(self.rig => link_health);
}
impl Arm for OverAHole {
    ffpick::forward_rig!(self.rig => Arm);
}
impl Gripper for OverAHole {
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.gripping = true;
        self.rig.grip(force_n, speed_mm_s)
    }
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        // The close pauses with `open_to(current width)`; only a real reopening ends the grip.
        if width_mm > self.rig.jaw_width() + 1e-9 {
            self.gripping = false;
        }
        self.rig.open_to(width_mm, speed_mm_s)
    }
    ffpick::forward_rig!(self.rig => jaw_width, jaws_busy);
}
impl Rig for OverAHole {
    ffpick::forward_rig!(self.rig => Rig);
}

/// Per attempt: its outcome and the seconds it spent in the Close and the Lift phases.
fn phase_seconds(
    rig: &mut dyn Rig,
    p: &Profile,
    seed: u64,
) -> Vec<(Option<AttemptOutcome>, f64, f64)> {
    PhaseLog::run(rig, p, seed)
        .per_attempt(&[Phase::Close, Phase::Lift])
        .into_iter()
        .map(|(o, t)| (o, t[0], t[1]))
        .collect()
}

fn over_a_hole(p: &Profile, seed: u64) -> Vec<(Option<AttemptOutcome>, f64, f64)> {
    let mut rig = OverAHole {
        rig: PileRig::new(p),
        gripping: false,
        rest_mm: p.sensor().depression_rest_mm,
    };
    phase_seconds(&mut rig, p, seed)
}

fn lift_seconds(p: &Profile, seed: u64) -> Vec<(Option<AttemptOutcome>, f64)> {
    let mut rig = PileRig::new(p);
    phase_seconds(&mut rig, p, seed)
        .into_iter()
        .map(|(o, _, lift)| (o, lift))
        .collect()
}

#[test]
fn a_close_waits_for_a_tip_over_a_hole_no_longer_than_its_pause_budget() {
    // One close per attempt: a straddle after a close on air or a shut lift would add another.
    let unbounded = small_campaign("m6-sim", 1, false)
        .edited(|r| {
            r.grasp.close_pause_s = None;
            r.grasp.straddle_width_mm = None;
            r.grasp.straddle_after_lift_shut = false;
        })
        .unwrap();
    let bounded = unbounded
        .edited(|r| r.grasp.close_pause_s = Some(0.2))
        .unwrap();
    let g = unbounded.grasp();
    let shut = g.open_width_mm / g.close_speed_mm_s;
    let limit = shut * 4.0 + 1.0;
    let (mut waited_out, mut closes) = (0, 0);
    for seed in 0..4 {
        // Paused from its first sample on, a close that catches nothing waits out its time limit.
        waited_out += over_a_hole(&unbounded, seed)
            .iter()
            .filter(|a| (a.1 - limit).abs() < 0.02)
            .count();
        for (_, close, _) in over_a_hole(&bounded, seed) {
            if close > 0.0 {
                closes += 1;
                // At most 0.2 s of pause, then the rest of the opening at the close speed.
                assert!(close < shut + 0.2 + 0.03, "seed {seed}: {close}");
            }
        }
    }
    assert!(
        waited_out > 0 && closes > 0,
        "waited out {waited_out}, closes {closes}"
    );
}

#[test]
fn only_the_first_part_of_the_check_lift_is_slow() {
    let all_slow = small_campaign("m6-sim", 1, false)
        .edited(|r| r.grasp.check_lift_slow_mm = None)
        .unwrap();
    let part = all_slow
        .edited(|r| r.grasp.check_lift_slow_mm = Some(5.0))
        .unwrap();
    let g = all_slow.grasp();
    assert!(g.lift_speed_mm_s > 2.0 * g.check_lift_speed_mm_s);
    let saved = (g.check_lift_mm - 5.0) * (1.0 / g.check_lift_speed_mm_s - 1.0 / g.lift_speed_mm_s);
    let mut lifted = 0;
    for seed in 0..6 {
        let (a, b) = (lift_seconds(&all_slow, seed), lift_seconds(&part, seed));
        // Both runs are the same up to the first lift, which the speeds alone change.
        let Some(i) = a.iter().position(|x| x.1 > 0.0) else {
            continue;
        };
        let ((o, lift_slow), (o2, lift_part)) = (a[i], b[i]);
        assert_eq!(o, o2, "seed {seed}");
        lifted += 1;
        // One more stop and start at the move's acceleration costs a few samples.
        let got = lift_slow - lift_part;
        assert!(
            (got - saved).abs() < 0.06,
            "seed {seed}: saved {got:.3} s, not {saved:.3}"
        );
    }
    assert!(lifted > 0, "no attempt reached the lift");
}

/// The pile rig with its gripper commands logged: `Some(width)` for an opening, `None` for a grip.
struct GripLog {
    rig: PileRig,
    log: Vec<Option<f64>>,
}
impl SensorStream for GripLog {
    ffpick::forward_rig!(self.rig => SensorStream);
}
impl Arm for GripLog {
    ffpick::forward_rig!(self.rig => Arm);
}
impl Gripper for GripLog {
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.log.push(None);
        self.rig.grip(force_n, speed_mm_s)
    }
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.log.push(Some(width_mm));
        self.rig.open_to(width_mm, speed_mm_s)
    }
    ffpick::forward_rig!(self.rig => jaw_width, jaws_busy);
}
impl Rig for GripLog {
    ffpick::forward_rig!(self.rig => Rig);
}

/// Over `seeds` tasks: attempts recorded as straddled, openings to `width` each followed by a
/// grip, and openings to `width` in all.
fn straddles(p: &Profile, seeds: u64, width: f64) -> (usize, usize, usize) {
    let (mut recorded, mut then_grip, mut spreads) = (0, 0, 0);
    for seed in 0..seeds {
        let mut rig = GripLog {
            rig: PileRig::new(p),
            log: Vec::new(),
        };
        let out = PhaseLog::run(&mut rig, p, seed).out;
        recorded += out.attempts.iter().filter(|a| a.straddled).count();
        for (i, c) in rig.log.iter().enumerate() {
            if *c == Some(width) {
                spreads += 1;
                then_grip += usize::from(rig.log.get(i + 1) == Some(&None));
            }
        }
    }
    (recorded, then_grip, spreads)
}

#[test]
fn a_close_on_air_spreads_the_tips_to_the_straddle_width_and_closes_once_more() {
    let width = 5.5;
    let off = small_campaign("m3-sim", 1, false)
        .edited(|r| r.grasp.straddle_width_mm = None)
        .unwrap();
    let on = off
        .edited(|r| r.grasp.straddle_width_mm = Some(width))
        .unwrap();
    let (recorded, then_grip, spreads) = straddles(&on, 6, width);
    assert!(recorded > 0, "no close on air in 6 tasks");
    // Each close on air spreads once, straight into the second close, and says so in the record.
    assert_eq!((then_grip, spreads), (recorded, recorded));
    assert_eq!(straddles(&off, 6, width), (0, 0, 0));
}
