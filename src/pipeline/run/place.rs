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

/// Where a grip went empty for good: the hand pose at the first sample from which Eq. 6 stayed
/// at or under the threshold.
pub(super) struct GripWatch {
    threshold: f64,
    emptied_at: Option<Pose>,
}

impl GripWatch {
    pub(super) fn see(&mut self, s: &Sample, hand: Pose) {
        if l2_norm(s) > self.threshold {
            self.emptied_at = None;
        } else if self.emptied_at.is_none() {
            self.emptied_at = Some(hand);
        }
    }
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
        self.watch = Some(GripWatch {
            threshold,
            emptied_at: None,
        });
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
            let at = watch.and_then(|w| w.emptied_at).unwrap_or(self.cmd);
            self.current().emptied_at_xy = Some([at.x, at.y]);
            // A bolt that slipped out over the output bin (half its length inside the walls)
            // fell where it was being taken; anywhere else, open back over the pick bin, not
            // here: whatever Eq. 6 missed must not land in the output bin unseen.
            let margin = self.p.object().length_mm / 2.0;
            if !inside_bin(out, at.x, at.y, margin) {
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
