//! Truth scoring: a short campaign through the virtual COBOTTA, scored from its truth side
//! channel, gives a Table II row (a success rate, bolts placed per task) beside the same tasks run
//! directly on the simulation, and its record says where the truth came from.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, cobotta_profile};
use ffpick::app::vs_direct::{Options, Side, compare_text, vs_direct};
use std::path::PathBuf;

#[test]
fn truth_scoring_gives_a_table_ii_row_on_a_short_campaign() {
    let profile = cobotta_profile()
        .edited(|raw| {
            raw.campaign.trials = 2;
            raw.campaign.estimation = false;
            raw.campaign.max_attempts = 2;
            raw.campaign.task_budget_s = 30.0;
        })
        .unwrap();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("truth-scoring");
    let _ = std::fs::remove_dir_all(&out);
    let opts = Options {
        speed: 1.0,
        watchdog_ms: Some(SLACK_WATCHDOG_MS),
        out: out.clone(),
    };
    let mut seen = Vec::new();
    let v = vs_direct(&profile, None, &opts, &mut |side, t| {
        seen.push((side, t.index))
    })
    .unwrap();
    assert_eq!(
        seen,
        vec![
            (Side::Direct, 0),
            (Side::Direct, 1),
            (Side::Cobotta, 0),
            (Side::Cobotta, 1)
        ]
    );
    assert_eq!(
        v.cobotta.manifest.scored_from.as_deref(),
        Some("virtual-cobotta truth")
    );
    assert_eq!(v.direct.manifest.scored_from, None);
    for t in &v.cobotta.tasks {
        assert!(
            t.outcome.placed_true.is_some(),
            "task {}: no truth",
            t.index
        );
        assert!(t.outcome.link.is_some(), "task {}: no link health", t.index);
    }
    let (d, c) = (v.direct.summary(), v.cobotta.summary());
    assert_eq!((d.trials, c.trials), (2, 2));
    assert_eq!(c.scored, 2, "{c:?}");
    let rate = c.success_rate.expect("a success rate from the truth");
    assert!((0.0..=1.0).contains(&rate));
    assert!(c.mean_task_time_s > 0.0);
    let text = compare_text(&v, "M6");
    assert!(
        text.contains("M6 — through the virtual COBOTTA (scored from virtual-cobotta truth)"),
        "{text}"
    );
    assert!(text.contains("M6 — directly on the simulation"), "{text}");
    assert!(text.contains("cobotta − direct: success "), "{text}");
    assert_eq!(
        text.lines()
            .filter(|l| l.starts_with("   1  ") || l.starts_with("   2  "))
            .count(),
        2,
        "{text}"
    );
}
