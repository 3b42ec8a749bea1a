//! Second step of profile loading: range checks with messages that name file, key and value.
//!
//! One `check_<section>` per profile section (rules that look at that section only), then
//! [`cross::check_cross`] for the rules that tie sections together; [`limits`] holds the
//! plausibility bounds. A new field gets its rule in its section's function; a rule that reads
//! two sections goes into `cross`; a new section gets a `check_<section>` called from
//! [`RawProfile::validate`].

mod checker;
mod cross;
pub mod limits;
mod motion;
mod physical;
mod setup;

use super::Profile;
use super::error::ProfileError;
use super::raw::*;
use checker::Checker;
use cross::check_cross;
use motion::{check_control, check_grasp, check_move_stop};
use physical::{check_finger, check_object, check_sensor};
use setup::{check_campaign, check_cell, check_estimator, check_rig, check_safety};
use std::path::Path;

/// The box every workspace corner must lie in, base frame, mm: x and y within the COBOTTA's
/// 342.5 mm reach from the J1 axis, z from below the base plate (bins sit on the table) to the
/// reach above the shoulder. A looser box cannot be reached, so it cannot be a real limit.
pub const REACH_BOX_MM: ([f64; 3], [f64; 3]) = ([-342.5, -342.5, -100.0], [342.5, 342.5, 520.0]);
/// ISO 10218-1's reduced speed for collaborative operation, mm/s: the guard never forwards a
/// faster set-point.
pub const COLLABORATIVE_SPEED_MM_S: f64 = 250.0;
/// Fastest jog, retract or home move a technician beside the arm gets, mm/s.
pub const MAX_JOG_SPEED_MM_S: f64 = 25.0;
/// About 1 g: more than the arm can follow with a payload, so a higher limit limits nothing.
pub const MAX_ACCEL_MM_S2: f64 = 10_000.0;
/// The sensor watchdog's longest allowed gap: at the collaborative speed the hand runs 12.5 mm
/// blind in 50 ms.
pub const WATCHDOG_MAX_MS: f64 = 50.0;
/// The longest b-CAP reply timeout: a stalled controller must be noticed (and the arm halted)
/// within about a second.
pub const BCAP_TIMEOUT_MAX_MS: u64 = 1000;
/// Keep-alives never stretch one call past this.
pub const BCAP_KEEPALIVE_CAP_MAX_MS: u64 = 60_000;

pub const CHANNEL_NAMES: [&str; 6] = ["t11", "t12", "t21", "t22", "d1", "d2"];

impl RawProfile {
    /// Check every value, section by section and then the rules across sections; the first
    /// failing rule is reported.
    pub fn validate(self, file: &Path) -> Result<Profile, ProfileError> {
        let mut c = Checker { file, error: None };
        check_object(&mut c, &self.object);
        check_finger(&mut c, &self.finger);
        check_sensor(&mut c, &self.sensor);
        check_control(&mut c, &self.control);
        check_grasp(&mut c, &self.grasp);
        check_move_stop(&mut c, &self.move_stop);
        check_estimator(&mut c, &self.estimator);
        check_rig(&mut c, &self.rig);
        check_safety(&mut c, &self.safety);
        if let Some(cell) = &self.cell {
            check_cell(&mut c, cell, &self.safety);
        }
        check_campaign(&mut c, &self.campaign);
        check_cross(&mut c, &self);
        match c.error {
            Some(e) => Err(e),
            None => Ok(Profile::from_checked(self, file.to_path_buf())),
        }
    }
}
