//! Moves that measure nothing: the approach to each attempt, with open jaws that carry nothing,
//! may ramp harder than the moves that may carry a bolt, which keep the move-and-stop's ramps.

use crate::common::phases::PhaseLog;
use crate::common::pile_rig::{PileRig, small_campaign};
use ffpick::pipeline::Phase;

#[test]
fn only_the_empty_approach_takes_the_harder_ramps() {
    let gentle = small_campaign("m6-sim", 1, false)
        .edited(|r| r.grasp.empty_accel_mm_s2 = None)
        .unwrap();
    let max = gentle.safety().max_accel_mm_s2;
    assert!(max > 1.5 * gentle.move_stop().accel_mm_s2);
    let hard = gentle
        .edited(|r| r.grasp.empty_accel_mm_s2 = Some(max))
        .unwrap();
    let phases = [Phase::Approach, Phase::Transport];
    let mut carried = 0;
    for seed in 0..4 {
        let a = PhaseLog::run(&mut PileRig::new(&gentle), &gentle, seed);
        let b = PhaseLog::run(&mut PileRig::new(&hard), &hard, seed);
        let (a, b) = (a.per_attempt(&phases), b.per_attempt(&phases));
        // Same start, same path: only the ramps of the first approach differ.
        let (approach_gentle, approach_hard) = (a[0].1[0], b[0].1[0]);
        assert!(
            approach_hard < approach_gentle - 0.05,
            "seed {seed}: {approach_hard:.3} s against {approach_gentle:.3} s"
        );
        for ((o1, t1), (o2, t2)) in a.iter().zip(&b) {
            assert_eq!(o1, o2, "seed {seed}");
            if t1[1] > 0.0 {
                carried += 1;
                assert!((t1[1] - t2[1]).abs() < 1e-6, "seed {seed}: {t1:?} {t2:?}");
            }
        }
    }
    assert!(carried > 0);
}
