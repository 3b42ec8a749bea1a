use super::*;
use crate::counting::CountEstimate;
use crate::pipeline::{Attempt, PhaseTimes};

fn outcome(time_s: f64, placed: u32, est: &[(u32, u32)]) -> TaskOutcome {
    TaskOutcome {
        seed: 0,
        end: TaskEnd::Placed,
        time_s,
        link: None,
        bin_check: None,
        phase_times: PhaseTimes::default(),
        attempts: est
            .iter()
            .map(|&(e, t)| Attempt {
                start_xy: [0.0, 0.0],
                converged: true,
                grasped: true,
                estimate: Some(CountEstimate {
                    count: e,
                    votes: [0; 3],
                }),
                true_held: Some(t),
                outcome: Some(AttemptOutcome::Held),
                held_after_lift: Some(t),
                ..Attempt::default()
            })
            .collect(),
        placed_true: Some(placed),
    }
}

#[test]
fn table_row_and_confusion_by_hand() {
    let o = [
        outcome(10.0, 1, &[(1, 1)]),
        outcome(20.0, 1, &[(2, 2), (1, 1)]),
        outcome(30.0, 2, &[(1, 3)]),
        outcome(40.0, 0, &[(0, 1), (1, 0)]),
    ];
    let s = summarize(&o);
    assert_eq!(s.trials, 4);
    assert_eq!(
        s.placed,
        Placed {
            one: 2,
            zero: 1,
            multiple: 1
        }
    );
    assert_eq!(s.success_rate, Some(0.5));
    assert_eq!(s.mean_task_time_s, 25.0);
    // 2 successes in 100 s of task time.
    assert!((s.picks_per_hour - 72.0).abs() < 1e-9);
    assert_eq!(s.confusion.0, [[0, 1, 0], [1, 2, 0], [0, 1, 1]]);
    assert_eq!(s.estimation_accuracy, Some(0.5));
    let j = s.to_json();
    assert_eq!(j["placed"]["multiple"], 1);
    assert!(
        s.to_json_line().starts_with(r#"{"trials":4,"success_rate":0.5,"mean_task_time_s":25.0,"placed":{"one":2,"zero":1,"multiple":1},"estimation_accuracy":0.5,"picks_per_hour":72"#),
        "{}",
        s.to_json_line()
    );
}

#[test]
fn tally_reads_the_same_summary_as_summarize_after_every_task() {
    let mut o = [
        outcome(10.0, 1, &[(1, 1)]),
        outcome(20.0, 1, &[(2, 2), (1, 1)]),
        outcome(30.0, 2, &[(1, 3)]),
    ];
    o[1].attempts[0].outcome = Some(AttemptOutcome::RodeOver);
    o[2].attempts[0].outcome = Some(AttemptOutcome::NoContact);
    let mut t = Tally::default();
    assert_eq!(t.summary(), summarize(&[]));
    for n in 1..=o.len() {
        t.add(&o[n - 1]);
        assert_eq!(t.tasks(), n as u64);
        assert_eq!(t.summary(), summarize(&o[..n]));
    }
    let s = t.summary();
    assert_eq!(s.outcomes.get(AttemptOutcome::Held), 2);
    assert_eq!(s.outcomes.get(AttemptOutcome::RodeOver), 1);
    assert_eq!(s.outcomes.with_contact(), 3);
    assert_eq!(s.hold_rate, Some(2.0 / 3.0));
}

#[test]
fn what_lay_between_the_tips_is_counted_per_outcome() {
    use crate::rig::BetweenTips;
    let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1), (1, 1)])];
    let a = &mut o[0].attempts;
    a[0].outcome = Some(AttemptOutcome::ClosedOnAir);
    a[0].between_tips = Some(BetweenTips {
        bolts: 2,
        top_axis_mm: Some(-1.5),
    });
    a[1].outcome = Some(AttemptOutcome::ClosedOnAir);
    a[1].between_tips = Some(BetweenTips::default());
    a[2].between_tips = Some(BetweenTips {
        bolts: 1,
        top_axis_mm: Some(0.4),
    });
    // A rig that cannot see (the arm) records nothing, and nothing is counted.
    a[3].between_tips = None;
    let s = summarize(&o);
    assert_eq!(s.closes_seen.get(AttemptOutcome::ClosedOnAir), 2);
    assert_eq!(s.bolt_between.get(AttemptOutcome::ClosedOnAir), 1);
    assert_eq!(s.bolt_above_tips.get(AttemptOutcome::ClosedOnAir), 0);
    assert_eq!(s.closes_seen.get(AttemptOutcome::Held), 1);
    assert_eq!(s.bolt_above_tips.get(AttemptOutcome::Held), 1);
    let text = s.to_text("sim");
    assert!(text.contains("closed on air 2/1/0 held 1/1/1"), "{text}");
}

#[test]
fn too_wide_drop_backs_are_counted_with_the_singles_among_them() {
    let mut o = [
        outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)]),
        outcome(20.0, 1, &[(1, 3)]),
    ];
    o[0].attempts[0].retry = Some(RetryReason::TooWide);
    o[0].attempts[1].retry = Some(RetryReason::TooWide);
    o[0].attempts[2].retry = Some(RetryReason::CountNotOne);
    o[1].attempts[0].retry = Some(RetryReason::TooWide);
    let s = summarize(&o);
    assert_eq!((s.too_wide, s.too_wide_not_many), (3, 1));
    assert!(
        s.to_json_line()
            .contains(r#","too_wide":3,"unfamiliar":0,"too_heavy":0,"intervals":{"#)
    );
    assert!(
        s.to_text("M3")
            .contains("too wide for one bolt: 3 (1 held fewer than two)")
    );
    assert!(!summarize(&o[1..1]).to_text("M3").contains("too wide"));
}

#[test]
fn reckoned_landings_are_checked_against_the_truth_in_the_output_bin() {
    let lost = |a: &mut Attempt, reckoned_in: bool, true_in: u32, near: bool| {
        a.fell_at_xy = Some([250.0, 40.0]);
        a.retry = (!reckoned_in).then_some(RetryReason::LostInTransport);
        a.true_in_output_bin = Some(true_in);
        a.landing_near_wall = near;
    };
    let mut o = [
        outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1)]),
        outcome(10.0, 1, &[(1, 1), (1, 1)]),
    ];
    // Task 1: reckoned out and it landed in (wrong, near the wall), then reckoned out and
    // nothing more landed (right, near the wall), then reckoned in and in (right).
    lost(&mut o[0].attempts[0], false, 1, true);
    lost(&mut o[0].attempts[1], false, 1, true);
    lost(&mut o[0].attempts[2], true, 2, false);
    // Task 2 starts from an empty bin again: reckoned in, nothing landed (wrong).
    lost(&mut o[1].attempts[0], true, 0, false);
    let s = summarize(&o);
    let l = |reckoned, scored, wrong| Landings {
        reckoned,
        scored,
        wrong,
    };
    assert_eq!(s.landings, l(4, 4, 2));
    assert_eq!(s.landings_near_a_wall, l(2, 2, 1));
    assert!(
        s.to_text("M6").contains(
            "landing reckoned: 4 (2 wrong by the sim's truth); near a wall, so either side: 2 (1 wrong by the sim's truth)"
        ),
        "{}",
        s.to_text("M6")
    );
    // Without truth (the real rig) only the counts.
    o[1].attempts[0].true_in_output_bin = None;
    let text = summarize(&o[1..]).to_text("M6");
    assert!(
        text.contains("landing reckoned: 1; near a wall, so either side: 0\n"),
        "{text}"
    );
    assert!(!summarize(&o[..0]).to_text("M6").contains("reckoned"));
}

#[test]
fn too_heavy_drop_backs_are_counted_with_the_singles_among_them() {
    let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
    o[0].attempts[0].retry = Some(RetryReason::TooHeavy);
    o[0].attempts[1].retry = Some(RetryReason::TooHeavy);
    o[0].attempts[2].retry = Some(RetryReason::TooWide);
    let s = summarize(&o);
    assert_eq!((s.too_heavy, s.too_heavy_not_many), (2, 1));
    assert!(s.to_json_line().contains(r#","too_heavy":2,"intervals":{"#));
    assert!(
        s.to_text("M6")
            .contains("heavier than one bolt: 2 (1 held fewer than two)")
    );
    assert!(!summarize(&o[1..1]).to_text("M6").contains("heavier"));
}

#[test]
fn weighings_with_a_sheet_at_the_end_of_its_range_are_counted() {
    let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
    o[0].attempts[0].load_saturated = true;
    o[0].attempts[2].load_saturated = true;
    let s = summarize(&o);
    assert_eq!(s.weighed_saturated, 2);
    assert!(
        s.to_text("M6")
            .contains("end of the sensor's d range (reads light): 2")
    );
    assert!(!summarize(&o[1..1]).to_text("M6").contains("d range"));
}

#[test]
fn bolts_spilled_outside_the_bins_are_counted_by_how_the_attempt_ended() {
    let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
    o[0].attempts[0].retry = Some(RetryReason::CountNotOne);
    o[0].attempts[0].dropped_outside = 2;
    o[0].attempts[1].retry = Some(RetryReason::LostInMoveStop);
    o[0].attempts[1].dropped_outside = 1;
    o[0].attempts[2].dropped_outside = 1;
    let s = summarize(&o);
    assert_eq!(s.dropped_outside.values().sum::<u64>(), 4);
    assert!(
        s.to_text("M6").contains(
            "outside both bins (sim): 4 (count not one 2, lost in move-stop 1, placed 1)"
        )
    );
    assert!(!summarize(&o[1..1]).to_text("M6").contains("outside both"));
}

#[test]
fn straddles_are_counted_with_the_holds_among_them() {
    let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1)])];
    o[0].attempts[0].straddled = true;
    o[0].attempts[0].outcome = Some(AttemptOutcome::ClosedOnAir);
    o[0].attempts[1].straddled = true;
    let s = summarize(&o);
    assert_eq!((s.straddled, s.straddled_held), (2, 1));
    assert!(
        s.to_text("M3")
            .contains("closes on air spread and closed again: 2 (1 held after the lift)")
    );
    o[0].attempts[0].straddled = false;
    o[0].attempts[1].straddled = false;
    assert!(!summarize(&o).to_text("M3").contains("spread and closed"));
}

#[test]
fn regrips_are_counted_with_the_holds_among_them_and_every_close_is_counted() {
    let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1), (1, 1)])];
    o[0].attempts[0].regripped = true;
    o[0].attempts[0].outcome = Some(AttemptOutcome::ShutOnLift);
    o[0].attempts[1].regripped = true;
    o[0].attempts[1].straddled = true;
    // Never closed: seating timed out.
    o[0].attempts[3].outcome = Some(AttemptOutcome::FeedbackTimeout);
    let s = summarize(&o);
    assert_eq!((s.regripped, s.regripped_held), (2, 1));
    // 2 + 3 + 1 closes; 2 of the attempts held.
    assert_eq!(s.closes, 6);
    let text = s.to_text("M6");
    assert!(text.contains("shuts on the lift gone back down, spread and closed again: 2 (1 held"));
    assert!(
        text.contains("closes: 6 (33.3 % per close held after the lift)"),
        "{text}"
    );
    for a in &mut o[0].attempts {
        (a.regripped, a.straddled) = (false, false);
    }
    let text = summarize(&o).to_text("M6");
    assert!(!text.contains("gone back down") && !text.contains("per close"));
}

#[test]
fn no_estimates_means_no_accuracy() {
    let s = summarize(&[outcome(5.0, 1, &[])]);
    assert_eq!(s.estimation_accuracy, None);
    assert!(s.to_json()["estimation_accuracy"].is_null());
}

#[test]
fn seats_are_counted_by_depth_with_the_holds_among_them() {
    assert_eq!(seat_depth_bin(-0.4), 0);
    assert_eq!(seat_depth_bin(0.999), 0);
    assert_eq!(seat_depth_bin(1.0), 1);
    assert_eq!(seat_depth_bin(4.9), 2);
    assert_eq!(seat_depth_bin(6.99), 3);
    assert_eq!(seat_depth_bin(7.0), 4);
    assert_eq!(seat_depth_bin(40.0), 4);
    let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1), (1, 1)])];
    let a = &mut o[0].attempts;
    a[0].seat_depth_mm = Some(0.2);
    a[0].outcome = Some(AttemptOutcome::ShutOnLift);
    a[1].seat_depth_mm = Some(8.5);
    a[2].seat_depth_mm = Some(7.0);
    a[2].outcome = Some(AttemptOutcome::ClosedOnAir);
    // Not converged: no seat, not counted.
    a[3].seat_depth_mm = None;
    let s = summarize(&o);
    assert_eq!(s.seats_by_depth, [1, 0, 0, 0, 2]);
    assert_eq!(s.seats_held_by_depth, [0, 0, 0, 0, 1]);
    let text = s.to_text("sim");
    assert!(
        text.contains(
            "by depth below the first contact: < 1 mm 1, 0 held · 1–3 mm 0, 0 held · 3–5 mm 0, 0 held · 5–7 mm 0, 0 held · ≥ 7 mm 2, 1 held\n"
        ),
        "{text}"
    );
    // A record without depths (the arm before they were recorded) prints no such line.
    assert!(
        !summarize(&[outcome(10.0, 1, &[(1, 1)])])
            .to_text("x")
            .contains("by depth")
    );
}

#[test]
fn every_summary_carries_95_percent_intervals_in_json_and_text() {
    let o = [
        outcome(10.0, 1, &[(1, 1)]),
        outcome(14.0, 0, &[(1, 0), (1, 0)]),
        outcome(12.0, 1, &[(1, 1)]),
        outcome(20.0, 1, &[(1, 1), (1, 1), (1, 1)]),
    ];
    let s = summarize(&o);
    let i = s.intervals;
    let success = i.success_rate.unwrap();
    // 3 of 4 scored: Wilson [0.301, 0.954].
    assert!((success.lo - 0.3006).abs() < 1e-3 && (success.hi - 0.9544).abs() < 1e-3);
    let time = i.mean_task_time_s.unwrap();
    assert!(time.contains(s.mean_task_time_s) && time.lo >= 10.0 && time.hi <= 20.0);
    assert!(i.mean_attempts.unwrap().contains(s.mean_attempts));
    let json = s.to_json();
    assert_eq!(json["intervals"]["success_rate"]["lo"], success.lo);
    assert!(
        s.to_text("M6")
            .contains("95 % intervals: success 30.1–95.4 %, mean time ")
    );
    // Nothing to bound, nothing printed.
    let none = summarize(&o[..0]);
    assert_eq!(none.intervals, Default::default());
    assert!(!none.to_text("M6").contains("intervals"));
}
