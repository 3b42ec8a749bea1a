//! Grasp detection (paper Eq. 6 and §III-D): the l2 norm of the grasp-direction deformations
//! against a threshold, checked right after closing and right before the move-and-stop (the paper's two), after
//! the move-and-stop when the count is estimated, and over the output bin before opening.

use crate::sensor::Sample;

/// Eq. 6: √(t11² + d1² + t12² + d2²).
pub fn l2_norm(s: &Sample) -> f64 {
    let [f1, f2] = s.fingers;
    (f1.t1 * f1.t1 + f1.d * f1.d + f2.t1 * f2.t1 + f2.d * f2.d).sqrt()
}

pub fn exceeds(s: &Sample, threshold: f64) -> bool {
    l2_norm(s) > threshold
}

/// The two checks of one pick.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct GraspChecks {
    /// l2 right after closing.
    pub after_close: f64,
    /// l2 right before the move-and-stop (after the lift).
    pub before_move: f64,
    /// l2 once the move-and-stop has rung out (only when the count is estimated): a bolt the
    /// move shook out leaves the grip empty, which the spectrum alone can read as one bolt.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub after_move_stop: Option<f64>,
    /// l2 over the output bin before opening: a grip emptied in transport is not placed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub before_place: Option<f64>,
}

impl GraspChecks {
    /// The paper's rule: grasped if either check says so.
    pub fn grasped(&self, threshold: f64) -> bool {
        self.after_close > threshold || self.before_move > threshold
    }

    /// The decision under the profile's rule.
    pub fn decide(&self, rule: crate::profile::GraspRule, threshold: f64) -> bool {
        match rule {
            crate::profile::GraspRule::Either => self.grasped(threshold),
            crate::profile::GraspRule::BeforeMove => self.before_move > threshold,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::FingerReading;

    #[test]
    fn eq6_by_hand() {
        let s = Sample {
            fingers: [
                FingerReading {
                    t1: 3.0,
                    t2: 9.0,
                    d: 0.4,
                },
                FingerReading {
                    t1: -2.0,
                    t2: -9.0,
                    d: 1.0,
                },
            ],
            ..Sample::default()
        };
        // 9 + 0.16 + 4 + 1 = 14.16; t2 does not enter Eq. 6.
        assert!((l2_norm(&s) - 14.16f64.sqrt()).abs() < 1e-12);
        assert!(exceeds(&s, 3.7));
        assert!(!exceeds(&s, 3.8));
    }

    #[test]
    fn either_check_suffices() {
        let t = 1.5;
        assert!(
            GraspChecks {
                after_close: 1.6,
                before_move: 0.5,
                ..GraspChecks::default()
            }
            .grasped(t)
        );
        assert!(
            GraspChecks {
                after_close: 0.5,
                before_move: 1.6,
                ..GraspChecks::default()
            }
            .grasped(t)
        );
        assert!(
            !GraspChecks {
                after_close: 1.5,
                before_move: 1.4,
                ..GraspChecks::default()
            }
            .grasped(t)
        );
    }
}
