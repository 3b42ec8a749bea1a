//! The paper's capture plan (§III-E.3): 20 samples per class, the one-bolt class as its four
//! grasp poses × 5 (Fig. 8), with progress counted from what a dataset already holds.

use super::SampleMeta;
use crate::rig::GraspPose;
use serde::{Deserialize, Serialize};

/// One cell of the plan. `pose: None` accepts any pose (classes 0 and 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanCell {
    pub count: u32,
    pub pose: Option<GraspPose>,
    pub target: u32,
    pub done: u32,
}

impl PlanCell {
    fn matches(&self, count: u32, pose: Option<GraspPose>) -> bool {
        self.count == count.min(2) && (self.pose.is_none() || self.pose == pose)
    }

    pub fn label(&self) -> String {
        match self.pose {
            Some(p) => format!("{} bolt, pose {}", self.count, p.number()),
            None => format!("{} bolts", self.count),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    pub cells: Vec<PlanCell>,
}

impl Plan {
    /// The paper's plan with nothing captured yet.
    pub fn paper() -> Plan {
        Plan::per_class(20)
    }

    /// The same shape with `per_class` samples per class (a multiple of 4 keeps the poses even;
    /// otherwise the first poses get the extra ones).
    pub fn per_class(per_class: u32) -> Plan {
        let mut cells = vec![PlanCell {
            count: 0,
            pose: None,
            target: per_class,
            done: 0,
        }];
        for (i, p) in GraspPose::ALL.iter().enumerate() {
            let target = per_class / 4 + u32::from((i as u32) < per_class % 4);
            cells.push(PlanCell {
                count: 1,
                pose: Some(*p),
                target,
                done: 0,
            });
        }
        cells.push(PlanCell {
            count: 2,
            pose: None,
            target: per_class,
            done: 0,
        });
        Plan { cells }
    }

    /// Progress counted from a dataset's samples.
    pub fn with_progress(mut self, samples: &[SampleMeta]) -> Plan {
        for s in samples {
            self.record(s.count(), s.grasp_pose());
        }
        self
    }

    /// Count one captured sample into the first matching cell.
    pub fn record(&mut self, count: u32, pose: Option<GraspPose>) {
        if let Some(c) = self.cells.iter_mut().find(|c| c.matches(count, pose)) {
            c.done += 1;
        }
    }

    /// The next (count, pose) to capture: the first cell that is not full, in plan order (class
    /// by class, so the technician changes bolts as seldom as possible).
    pub fn next(&self) -> Option<(u32, Option<GraspPose>)> {
        self.cells
            .iter()
            .find(|c| c.done < c.target)
            .map(|c| (c.count, c.pose))
    }

    /// The next pose for a given count: for one bolt the least-filled pose, otherwise none.
    pub fn next_pose_for(&self, count: u32) -> Option<GraspPose> {
        if count != 1 {
            return None;
        }
        self.cells
            .iter()
            .filter(|c| c.count == 1)
            .min_by_key(|c| (c.done as i64 - c.target as i64, c.done))
            .and_then(|c| c.pose)
    }

    pub fn target(&self) -> u32 {
        self.cells.iter().map(|c| c.target).sum()
    }

    /// Captured samples that count toward the plan (extras beyond a cell's target included).
    pub fn done(&self) -> u32 {
        self.cells.iter().map(|c| c.done.min(c.target)).sum()
    }

    pub fn is_complete(&self) -> bool {
        self.next().is_none()
    }
}

/// Progress of the picked samples beside the paper's staged plan: per class, picked samples
/// against the paper's 20. Blind picks seldom hold two bolts, so class 2 is filled up to its
/// target with staged two-bolt samples; [`PickedPlan::staged_two_needed`] says how many.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PickedPlan {
    /// Picked samples per class 0, 1, 2.
    pub picked: [u32; 3],
    /// Staged (or placed) samples per class.
    pub staged: [u32; 3],
    /// Target per class (the paper's 20).
    pub per_class: u32,
}

impl PickedPlan {
    pub fn of(samples: &[SampleMeta]) -> PickedPlan {
        let mut p = PickedPlan {
            picked: [0; 3],
            staged: [0; 3],
            per_class: Plan::paper().cells[0].target,
        };
        for s in samples {
            let k = s.count().min(2) as usize;
            if s.labels.origin == Some(crate::estimate::Origin::Picked) {
                p.picked[k] += 1;
            } else {
                p.staged[k] += 1;
            }
        }
        p
    }

    /// Staged two-bolt samples still needed for class 2 to reach its target with the picked ones.
    pub fn staged_two_needed(&self) -> u32 {
        self.per_class
            .saturating_sub(self.picked[2])
            .saturating_sub(self.staged[2])
    }

    /// Picked samples still wanted for classes 0 and 1.
    pub fn picked_needed(&self, class: usize) -> u32 {
        self.per_class.saturating_sub(self.picked[class.min(2)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_plan_walks_class_by_class_and_pose_by_pose() {
        let mut plan = Plan::paper();
        assert_eq!(plan.target(), 60);
        let mut seq = Vec::new();
        while let Some((c, p)) = plan.next() {
            seq.push((c, p));
            plan.record(c, p);
        }
        assert_eq!(seq.len(), 60);
        assert_eq!(seq.iter().filter(|s| s.0 == 0).count(), 20);
        for p in GraspPose::ALL {
            assert_eq!(seq.iter().filter(|s| *s == &(1, Some(p))).count(), 5);
        }
        assert_eq!(seq[20], (1, Some(GraspPose::HeadHorizontal)));
        assert_eq!(seq[59], (2, None));
        assert!(plan.is_complete() && plan.done() == 60);
    }

    #[test]
    fn picked_plan_fills_class_two_with_staged_samples() {
        use crate::dataset::Labels;
        let meta = |count: u32, picked: bool| {
            let mut labels = Labels {
                count,
                pose: None,
                object: "M6".into(),
                rig: "t".into(),
                timestamp: String::new(),
                profile_hash: String::new(),
                seed: None,
                held: None,
                origin: None,
                outcome: None,
                source: None,
                rig_kind: None,
            };
            if picked {
                labels.origin = Some(crate::estimate::Origin::Picked);
            }
            SampleMeta {
                file: "x".into(),
                labels,
            }
        };
        let mut s = vec![meta(2, true), meta(2, true), meta(2, false), meta(1, true)];
        s.extend((0..5).map(|_| meta(0, true)));
        let p = PickedPlan::of(&s);
        assert_eq!((p.picked, p.staged), ([5, 1, 2], [0, 0, 1]));
        assert_eq!(p.staged_two_needed(), 17);
        assert_eq!((p.picked_needed(0), p.picked_needed(1)), (15, 19));
    }

    #[test]
    fn one_bolt_without_pose_fills_the_emptiest_pose() {
        let mut plan = Plan::paper();
        plan.record(1, Some(GraspPose::HeadHorizontal));
        plan.record(1, Some(GraspPose::HeadVertical));
        assert_eq!(plan.next_pose_for(1), Some(GraspPose::ShaftHorizontal));
        // Two-bolt samples count whatever pose they were staged in.
        plan.record(2, Some(GraspPose::ShaftVertical));
        assert_eq!(plan.cells[5].done, 1);
        assert_eq!(plan.next_pose_for(2), None);
    }
}
