//! Taking a grasped bolt to the output bin: the transport with the grip watched, Eq. 6 once more
//! over the bin (check 4), and the release.

use super::{AttemptEnd, Halt, RELEASE_S, Runner};
use crate::grasp::l2_norm;
use crate::pipeline::geometry::{inside_bin, over_bin};
use crate::pipeline::{AttemptOutcome, Phase, RetryReason};
use crate::pose::Pose;
use crate::profile::{BinSection, STANDARD_GRAVITY_MM_S2};
use crate::rig::Rig;
use crate::sensor::Sample;

/// Clearance of the fingertips above the output bin's rim when opening.
const PLACE_CLEARANCE_MM: f64 = 5.0;

/// How far the reckoned point where a lost bolt falls past the rim may be from where it really
/// does, mm. Measured in the sim (assumption for the real rig): over 28 bolts lost in motion
/// the reckoning erred by 10.8 mm on average along y and 12.3 mm along x, unbiased, and by
/// less than 22 / 23 mm in 9 of 10. The bolt leaves 5–60 ms after Eq. 6 reads empty and with
/// its own velocity, pushed out by the closing jaws; neither shows in the sheets.
const LANDING_ERROR_MM: f64 = 22.0;

/// Whether a bolt reckoned to fall past the rim at `xy` may have landed on either side of a
/// wall of `bin`: within [`LANDING_ERROR_MM`] of one, inside or out.
fn near_a_wall(bin: &BinSection, [x, y]: [f64; 2]) -> bool {
    inside_bin(bin, x, y, -LANDING_ERROR_MM) && !inside_bin(bin, x, y, LANDING_ERROR_MM)
}

/// Where a grip went empty for good: the hand pose at the first sample from which Eq. 6 stayed
/// at or under the threshold, and the hand's horizontal velocity there (mm/s).
pub(super) struct GripWatch {
    threshold: f64,
    period_s: f64,
    last: Option<Pose>,
    emptied_at: Option<(Pose, [f64; 2])>,
}

impl GripWatch {
    fn new(threshold: f64, period_s: f64) -> GripWatch {
        GripWatch {
            threshold,
            period_s,
            last: None,
            emptied_at: None,
        }
    }

    pub(super) fn see(&mut self, s: &Sample, hand: Pose) {
        let v = self.last.map_or([0.0; 2], |l| {
            [
                (hand.x - l.x) / self.period_s,
                (hand.y - l.y) / self.period_s,
            ]
        });
        self.last = Some(hand);
        if l2_norm(s) > self.threshold {
            self.emptied_at = None;
        } else if self.emptied_at.is_none() {
            self.emptied_at = Some((hand, v));
        }
    }
}

/// Where a bolt let go at `at` with the hand moving at `v` is when it falls past `z`: it keeps
/// the hand's horizontal velocity while it falls (air drag is negligible over a few cm).
fn falling_xy(at: &Pose, v: [f64; 2], z: f64) -> [f64; 2] {
    let t = (2.0 * (at.z - z).max(0.0) / STANDARD_GRAVITY_MM_S2).sqrt();
    [at.x + v[0] * t, at.y + v[1] * t]
}

/// Whether a bolt let go at `at` with the hand moving at `v` ends in `bin`, and where it falls
/// past the rim. A held bolt's centre of mass hangs within a few mm of the fingertip bottoms (the
/// hand pose). Let go over the bin (`thick_mm`, one bolt thickness, inside its walls), it is in
/// unless it is beyond a wall by rim height (it flew over; short of the far wall's top it hits the
/// wall and drops inside). Let go short of the bin, it gets in only when it is a bolt thickness
/// past the near wall by rim height: nearer, it lands on the rim and may fall either way.
fn falls_into(bin: &BinSection, at: &Pose, v: [f64; 2], thick_mm: f64) -> (bool, [f64; 2]) {
    let [x, y] = falling_xy(at, v, bin.center_mm[2] + bin.size_mm[2]);
    let over_the_bin = inside_bin(bin, at.x, at.y, thick_mm);
    let inside = inside_bin(bin, x, y, 0.0) && (over_the_bin || inside_bin(bin, x, y, thick_mm));
    (inside, [x, y])
}

impl Runner<'_> {
    /// Transport, check 4, and open over the output bin; a grip found empty there is placed when
    /// it emptied over the bin, else retried from over the pick bin.
    pub(super) fn transport_and_place(
        &mut self,
        outcome: AttemptOutcome,
    ) -> Result<AttemptEnd, Halt> {
        self.enter(Phase::Transport);
        let threshold = self.p.grasp().l2_threshold;
        let out = &self.p.rig().output_bin;
        let z = out.center_mm[2] + out.size_mm[2] + PLACE_CLEARANCE_MM;
        let over = over_bin(out, z);
        self.watch = Some(GripWatch::new(threshold, self.p.period_s()));
        self.transit(over)?;
        let watch = self.watch.take();
        self.enter(Phase::Place);
        // Eq. 6 once more over the output bin: a bolt that slipped out on the way (or a grasp
        // that only check 1 saw) would otherwise count as placed with nothing placed.
        let before_place = self.check(4)?;
        if let Some(c) = self.current().checks.as_mut() {
            c.before_place = Some(before_place);
        }
        if before_place <= threshold {
            // Not emptied on the way: it slipped out while the hand stood over the bin.
            let (at, v) = watch
                .and_then(|w| w.emptied_at)
                .unwrap_or((self.cmd, [0.0; 2]));
            self.current().emptied_at_xy = Some([at.x, at.y]);
            // A bolt that fell outside the output bin: open back over the pick bin, not here, so
            // whatever Eq. 6 missed cannot land in the output bin unseen.
            let thick = self.p.object().screw_diameter_mm;
            let (inside, fell_at) = falls_into(out, &at, v, thick);
            self.current().fell_at_xy = Some(fell_at);
            self.current().landing_near_wall = near_a_wall(out, fell_at);
            if !inside {
                return self.retry_from_the_pick_bin(outcome);
            }
        }
        self.emit_end(outcome);
        self.open()?;
        self.hold(RELEASE_S)?;
        if before_place <= threshold {
            self.note_where_it_landed();
        }
        Ok(AttemptEnd::Placed)
    }

    /// Back over the pick bin with the jaws as they are, open there, and retry.
    fn retry_from_the_pick_bin(&mut self, outcome: AttemptOutcome) -> Result<AttemptEnd, Halt> {
        let bin = &self.p.rig().bin;
        let back = over_bin(bin, bin.center_mm[2] + self.p.control().approach_height_mm);
        self.transit(back)?;
        self.drop_back(false)?;
        self.note_where_it_landed();
        self.end(outcome, RetryReason::LostInTransport)
    }

    /// The sim's count in the output bin once a lost bolt has had time to land: read at check 4
    /// itself, a bolt that slipped out during the check was still falling and read as not in.
    fn note_where_it_landed(&mut self) {
        self.current().true_in_output_bin = self.m.ground_truth().map(|t| t.in_output_bin);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bolt_let_go_in_motion_falls_on_by_its_fall_time() {
        let at = Pose::at(250.0, 40.0, 45.0);
        // √(2 · 45 mm / g) = 95.8 ms of fall at 200 mm/s along y: 19.2 mm on.
        let [x, y] = falling_xy(&at, [0.0, 200.0], 0.0);
        assert!((x - 250.0).abs() < 1e-12);
        assert!((y - 59.16).abs() < 0.01, "at y {y}");
        assert_eq!(falling_xy(&at, [0.0; 2], 0.0), [250.0, 40.0]);
        // Let go below that height it is already there, not NaN.
        assert_eq!(falling_xy(&at, [0.0, 200.0], 60.0), [250.0, 40.0]);
    }

    fn output_bin() -> BinSection {
        BinSection {
            center_mm: [250.0, 70.0, 0.0],
            size_mm: [60.0, 50.0, 30.0],
            yaw_deg: 0.0,
        }
    }

    #[test]
    fn a_bolt_inside_the_walls_as_it_falls_past_the_rim_is_in_the_bin() {
        let bin = output_bin();
        // Let go 75 mm up at y 64.5, still at 200 mm/s toward the far wall (y 95): 95.8 ms to
        // the rim, 19.2 mm on. It reaches the floor 5.7 mm short of the wall, within half an
        // M6's length (9 mm) of it, and is in the bin all the same.
        let at = Pose::at(252.0, 64.5, 75.0);
        let (inside, [_, y]) = falls_into(&bin, &at, [0.0, 200.0], 6.0);
        assert!(inside && (y - 83.66).abs() < 0.01, "y {y}");
        assert!((falling_xy(&at, [0.0, 200.0], 0.0)[1] - 89.23).abs() < 0.01);
        // At 300 mm/s it meets the far wall below the rim and drops inside; at 320 mm/s it is
        // past the wall when it reaches rim height: over it, out.
        assert!(falling_xy(&at, [0.0, 300.0], 0.0)[1] > 95.0);
        assert!(falls_into(&bin, &at, [0.0, 300.0], 6.0).0);
        assert!(!falls_into(&bin, &at, [0.0, 320.0], 6.0).0);
        // Standing still over the bin: in.
        assert!(falls_into(&bin, &at, [0.0; 2], 6.0).0);
    }

    #[test]
    fn a_landing_within_the_reckoning_error_of_a_wall_is_near_it_on_either_side() {
        // Walls at x 220 / 280 and y 45 / 95.
        let bin = output_bin();
        let near = |x, y| near_a_wall(&bin, [x, y]);
        assert!(!near(250.0, 70.0), "the middle");
        assert!(near(250.0, 40.7), "4.3 mm short of the near wall");
        assert!(near(250.0, 24.4), "20.6 mm short of it");
        assert!(near(250.0, 66.0), "21 mm inside it");
        assert!(near(270.0, 70.0), "10 mm inside the x wall");
        assert!(!near(250.0, 67.5), "22.5 mm inside the near wall");
        assert!(!near(250.0, 22.5), "22.5 mm short of it");
        assert!(!near(190.0, 70.0), "30 mm beside the bin");
        assert!(
            near(295.0, 110.0),
            "off a corner, within 22 mm of both walls"
        );
    }

    #[test]
    fn a_bolt_let_go_short_of_the_bin_needs_a_bolt_thickness_past_the_near_wall() {
        let bin = output_bin();
        // 5 mm short of the near wall (y 45), 75 mm up, at 200 mm/s: over the rim by y 59.2.
        assert!(falls_into(&bin, &Pose::at(250.0, 40.0, 75.0), [0.0, 200.0], 6.0).0);
        // 18 mm short: at rim height 1.2 mm past the wall, less than an M6's thickness (6 mm),
        // so on the rim: out; 12 mm short, 7.2 mm past it: in.
        let (inside, [_, y]) = falls_into(&bin, &Pose::at(250.0, 27.0, 75.0), [0.0, 200.0], 6.0);
        assert!(!inside && (y - 46.16).abs() < 0.01, "y {y}");
        assert!(falls_into(&bin, &Pose::at(250.0, 33.0, 75.0), [0.0, 200.0], 6.0).0);
        // Just above the rim it meets the wall's outside; standing still, or beside the bin, it
        // never gets in.
        let (inside, [_, y]) = falls_into(&bin, &Pose::at(250.0, 40.0, 31.0), [0.0, 200.0], 6.0);
        assert!(!inside && y < 45.0, "y {y}");
        assert!(!falls_into(&bin, &Pose::at(250.0, 40.0, 75.0), [0.0; 2], 6.0).0);
        assert!(!falls_into(&bin, &Pose::at(200.0, 70.0, 75.0), [0.0, 200.0], 6.0).0);
    }
}
