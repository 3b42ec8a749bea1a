//! Taking a grasped bolt to the output bin: the transport with the grip watched, Eq. 6 once more
//! over the bin (check 4), and the release.

use super::{AttemptEnd, Halt, RELEASE_S, Runner};
use crate::grasp::l2_norm;
use crate::pipeline::geometry::{inside_bin, over_bin};
use crate::pipeline::{AttemptOutcome, Phase, RetryReason};
use crate::pose::Pose;
use crate::sensor::Sample;

/// Clearance of the fingertips above the output bin's rim when opening.
const PLACE_CLEARANCE_MM: f64 = 5.0;

/// Standard gravity, mm/s².
const GRAVITY_MM_S2: f64 = 9806.65;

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

/// Where a bolt let go at `at` with the hand moving at `v` lands on a floor at `floor_z`: it keeps
/// the hand's horizontal velocity while it falls (air drag is negligible over a few cm).
fn landing_xy(at: &Pose, v: [f64; 2], floor_z: f64) -> [f64; 2] {
    let t = (2.0 * (at.z - floor_z).max(0.0) / GRAVITY_MM_S2).sqrt();
    [at.x + v[0] * t, at.y + v[1] * t]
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
            // A bolt that slipped out and lands in the output bin (half its length inside the
            // walls) fell where it was being taken — one let go at transport speed just short of
            // the wall still lands inside; anywhere else, open back over the pick bin, not here:
            // whatever Eq. 6 missed must not land in the output bin unseen.
            let margin = self.p.object().length_mm / 2.0;
            let [x, y] = landing_xy(&at, v, out.center_mm[2]);
            if !inside_bin(out, x, y, margin) {
                return self.retry_from_the_pick_bin(outcome);
            }
        }
        self.emit_end(outcome);
        self.open()?;
        self.hold(RELEASE_S)?;
        Ok(AttemptEnd::Placed)
    }

    /// Back over the pick bin with the jaws as they are, open there, and retry.
    fn retry_from_the_pick_bin(&mut self, outcome: AttemptOutcome) -> Result<AttemptEnd, Halt> {
        let bin = &self.p.rig().bin;
        let back = over_bin(bin, bin.center_mm[2] + self.p.control().approach_height_mm);
        self.transit(back)?;
        self.drop_back(false)?;
        self.end(outcome, RetryReason::LostInTransport)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bolt_let_go_in_motion_lands_ahead_by_its_fall_time() {
        let at = Pose::at(250.0, 40.0, 45.0);
        // √(2 · 45 mm / g) = 95.8 ms of fall at 200 mm/s along y: 19.2 mm on.
        let [x, y] = landing_xy(&at, [0.0, 200.0], 0.0);
        assert!((x - 250.0).abs() < 1e-12);
        assert!((y - 59.16).abs() < 0.01, "lands at y {y}");
        assert_eq!(landing_xy(&at, [0.0; 2], 0.0), [250.0, 40.0]);
        // Below the floor (a bad height) it falls no time, not NaN.
        assert_eq!(landing_xy(&at, [0.0, 200.0], 60.0), [250.0, 40.0]);
    }
}
