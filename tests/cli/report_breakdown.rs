//! `ffpick report` on a hand-made record: the attempts by outcome in the text and the SVG (bars
//! with counts, close courses by class), with the numbers worked out by hand.

use crate::common;

use ffpick::campaign::plot::{CURVES_PER_CLASS, report_svg};
use ffpick::campaign::{TaskRecord, summarize};
use ffpick::pipeline::{Attempt, AttemptOutcome, PhaseTimes, TaskEnd, TaskOutcome};
use ffpick::profile::Profile;
use ffpick::records::{self, Manifest};
use std::path::PathBuf;
use std::process::Command;

use AttemptOutcome::*;

fn attempt(outcome: AttemptOutcome, close: &[f64]) -> Attempt {
    Attempt {
        start_xy: [250.0, -60.0],
        contact_s: outcome.had_contact().then_some(1.0),
        converged: true,
        grasped: outcome == Held,
        outcome: Some(outcome),
        held_after_lift: Some(u32::from(outcome == Held)),
        close_sum_mm: close.to_vec(),
        ..Attempt::default()
    }
}

fn task(index: u64, end: TaskEnd, placed: u32, attempts: Vec<Attempt>) -> TaskRecord {
    TaskRecord {
        index,
        outcome: TaskOutcome {
            seed: index,
            end,
            time_s: 10.0 + index as f64,
            phase_times: PhaseTimes::default(),
            attempts,
            placed_true: Some(placed),
            link: None,
            bin_check: None,
        },
    }
}

/// 9 attempts: one of each class and two held; 8 touched the pile, so the hold rate is 2/8.
fn tasks() -> Vec<TaskRecord> {
    vec![
        task(
            0,
            TaskEnd::Placed,
            1,
            vec![
                attempt(NoContact, &[]),
                attempt(ClosedOnAir, &[1.0, 1.0, 0.9, 0.8]),
                attempt(Held, &[1.0, 0.95, 0.9, 0.85, 0.82]),
            ],
        ),
        task(
            1,
            TaskEnd::Placed,
            1,
            vec![
                attempt(RodeOver, &[1.0, 1.1, 1.3, 1.44]),
                attempt(ShutOnLift, &[1.0, 1.0, 0.95]),
                attempt(Held, &[1.0, 0.9, 0.82]),
            ],
        ),
        task(
            2,
            TaskEnd::AttemptsExhausted,
            0,
            vec![
                attempt(SqueezedThenLost, &[1.0, 1.2, 1.4]),
                attempt(OneFinger, &[]),
                attempt(FeedbackTimeout, &[]),
            ],
        ),
    ]
}

#[test]
fn text_and_svg_carry_the_breakdown() {
    let t = tasks();
    let s = summarize(t.iter().map(|r| &r.outcome));
    let text = s.to_text("M6");
    assert!(
        text.contains("attempts: 9 (8 with contact), held after the lift 25.0 %"),
        "{text}"
    );
    for part in [
        "no contact [N] 1",
        "feedback timeout [T] 1",
        "one finger [1] 1",
        "rode over [R] 1",
        "closed on air [A] 1",
        "shut on the lift [S] 1",
        "squeezed, lost [L] 1",
        "held [H] 2",
    ] {
        assert!(text.contains(part), "{part} missing from\n{text}");
    }

    // 10 ms between the recorded close values.
    let svg = report_svg("M6", &t, &s, 0.01);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("task time"), "the histogram is still there");
    assert!(svg.contains("attempts by outcome: 9 (8 with contact), held after the lift 25.0 %"));
    for (o, n) in [
        (NoContact, 1),
        (FeedbackTimeout, 1),
        (OneFinger, 1),
        (RodeOver, 1),
        (ClosedOnAir, 1),
        (ShutOnLift, 1),
        (SqueezedThenLost, 1),
        (Held, 2),
    ] {
        let bar = format!("<title>{}: {n}</title>", o.name());
        assert!(svg.contains(&bar), "{bar} missing");
        let label = format!(">{} {}</text>", o.letter(), o.name());
        assert!(svg.contains(&label), "{label} missing");
    }
    // One curve per attempt that closed: A, R, S, L and two H.
    assert_eq!(svg.matches("<polyline").count(), 6);
    assert_eq!(svg.matches("<title>held</title>").count(), 2);
    assert_eq!(svg.matches("<title>rode over</title>").count(), 1);
    // The longest close has 5 values: 0.04 s. Values 0.80–1.44 mm, padded by 0.05 mm (5 % of
    // the span would be less).
    assert!(svg.contains(">0.04</text>"));
    assert!(svg.contains(">1.49</text>") && svg.contains(">0.75</text>"));
    // The held curve of 5 values ends at the right edge, at 0.82 mm, with its letter beside it.
    let held = svg
        .lines()
        .find(|l| l.contains("<title>held</title>"))
        .unwrap();
    assert!(
        held.contains("points=\"470.0,"),
        "starts at the left edge: {held}"
    );
    let y = 390.0 + 180.0 * (1.49 - 0.82) / (1.49 - 0.75);
    assert!(held.contains(&format!(" 790.0,{y:.1}\"")), "{held}");
    assert!(svg.contains(&format!(
        r##"<text x="793.0" y="{:.1}" fill="#3a7d44" font-weight="bold">H</text>"##,
        y + 4.0
    )));
    for legend in [
        "H held (2)",
        "R rode over (1)",
        "A closed on air (1)",
        "S shut on the lift (1)",
        "L squeezed, lost (1)",
    ] {
        assert!(svg.contains(legend), "{legend} missing from the legend");
    }
}

#[test]
fn at_most_a_few_curves_per_class() {
    let many: Vec<Attempt> = (0..CURVES_PER_CLASS + 4)
        .map(|i| attempt(Held, &[1.0, 0.9 - i as f64 * 0.01]))
        .collect();
    let t = vec![task(0, TaskEnd::Placed, 1, many)];
    let s = summarize(t.iter().map(|r| &r.outcome));
    let svg = report_svg("M6", &t, &s, 0.01);
    assert!(svg.contains("<title>held: 7</title>"));
    assert_eq!(svg.matches("<polyline").count(), CURVES_PER_CLASS);
    assert!(svg.contains(&format!("H held ({CURVES_PER_CLASS})")));
}

#[test]
fn no_close_recorded_says_so() {
    let t = vec![task(
        0,
        TaskEnd::AttemptsExhausted,
        0,
        vec![attempt(NoContact, &[])],
    )];
    let s = summarize(t.iter().map(|r| &r.outcome));
    let svg = report_svg("M6", &t, &s, 0.01);
    assert!(svg.contains("no close recorded"));
    assert_eq!(svg.matches("<polyline").count(), 0);
    // Nothing touched the pile: no hold rate to print.
    assert!(svg.contains("attempts by outcome: 1<"));
}

#[test]
fn the_command_prints_and_draws_the_breakdown() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-breakdown");
    let _ = std::fs::remove_dir_all(&root);
    let dir = root.join("rec");
    let profile = Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml"))
        .unwrap()
        .edited(|r| r.campaign.trials = 3)
        .unwrap();
    let manifest = Manifest::new(&profile, None, "hand-made".into());
    let mut w = records::create(&dir, &profile, &manifest).unwrap();
    for t in tasks() {
        w.write(&t).unwrap();
    }
    let svg = root.join("report.svg");
    let out = common::run_ok(
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .arg("report")
            .arg(&dir)
            .arg("--svg")
            .arg(&svg),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("attempts: 9 (8 with contact), held after the lift 25.0 %"),
        "{stdout}"
    );
    assert!(stdout.contains("held [H] 2"), "{stdout}");
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.contains("<title>held: 2</title>"));
    assert_eq!(drawn.matches("<polyline").count(), 6);
    // The profile's 5 ms period, every 2nd sample: the longest close (5 values) is 0.04 s.
    assert!(drawn.contains(">0.04</text>"));
}
