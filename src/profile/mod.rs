//! Run profiles: TOML in two steps — serde raw sections (`deny_unknown_fields`), then
//! [`RawProfile::validate`] into a checked [`Profile`]. Every range error names file, key and value.

pub mod docs;
mod error;
mod overrides;
mod raw;
pub mod tunables;
mod validate;

pub use error::ProfileError;
pub use raw::*;
pub use validate::{
    BCAP_KEEPALIVE_CAP_MAX_MS, BCAP_TIMEOUT_MAX_MS, COLLABORATIVE_SPEED_MM_S, MAX_ACCEL_MM_S2,
    MAX_JOG_SPEED_MM_S, REACH_BOX_MM, WATCHDOG_MAX_MS,
};

use std::path::{Path, PathBuf};

/// Standard gravity, mm/s².
pub const STANDARD_GRAVITY_MM_S2: f64 = 9806.65;

/// A profile whose every value has been range-checked. Fields are public for reading; edits go
/// through [`Profile::set_gain`] (or a fresh `validate`) so the checks cannot be skipped.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    raw: RawProfile,
    /// Where it was loaded from, for messages and records (`<memory>` if built in code).
    pub source: PathBuf,
}

/// The default profile the TUI opens.
pub const DEFAULT_PROFILE: &str = "profiles/m6-sim.toml";

impl Profile {
    /// Read, parse and validate a profile file.
    pub fn load(path: impl AsRef<Path>) -> Result<Profile, ProfileError> {
        let path = path.as_ref();
        let text = crate::fsio::read_text(path, crate::fsio::FileKind::Profile)
            .map_err(ProfileError::Io)?;
        Self::from_toml(&text, path)
    }

    /// Parse and validate TOML text; `path` is only used in messages.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Profile, ProfileError> {
        let path = path.as_ref();
        let raw: RawProfile =
            toml::from_str(text).map_err(|e| ProfileError::parse(path, text, &e))?;
        raw.validate(path)
    }

    pub(crate) fn from_checked(raw: RawProfile, source: PathBuf) -> Profile {
        Profile { raw, source }
    }

    pub fn object(&self) -> &ObjectSection {
        &self.raw.object
    }
    pub fn finger(&self) -> &FingerSection {
        &self.raw.finger
    }
    /// Spring-damper constants of the selected sheet shape.
    pub fn sheet(&self) -> &SheetSection {
        match self.raw.finger.sheet {
            SheetShape::Bar => &self.raw.finger.bar,
            SheetShape::Cross => &self.raw.finger.cross,
        }
    }
    pub fn sensor(&self) -> &SensorSection {
        &self.raw.sensor
    }
    /// How far one held bolt lowers d1 + d2, mm: its weight shared by the two sheets' `d` springs.
    pub fn bolt_load_mm(&self) -> f64 {
        let g_m_s2 = STANDARD_GRAVITY_MM_S2 / 1000.0;
        self.raw.object.mass_g * 1e-3 * g_m_s2 / self.sheet().d_stiffness_n_per_m * 1e3
    }
    pub fn control(&self) -> &ControlSection {
        &self.raw.control
    }
    pub fn grasp(&self) -> &GraspSection {
        &self.raw.grasp
    }
    pub fn move_stop(&self) -> &MoveStopSection {
        &self.raw.move_stop
    }
    pub fn estimator(&self) -> &EstimatorSection {
        &self.raw.estimator
    }
    pub fn rig(&self) -> &RigSection {
        &self.raw.rig
    }
    pub fn safety(&self) -> &SafetySection {
        &self.raw.safety
    }
    pub fn campaign(&self) -> &CampaignSection {
        &self.raw.campaign
    }
    /// The `[cell]` table, its defaults when absent.
    pub fn cell(&self) -> CellSection {
        self.raw.cell.clone().unwrap_or_default()
    }
    pub fn raw(&self) -> &RawProfile {
        &self.raw
    }

    /// Serialise back to TOML (the resolved profile stored in records; `ffpick check` prints it).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.raw).expect("a checked profile always serialises")
    }

    /// Sample period of the sensor stream, seconds.
    pub fn period_s(&self) -> f64 {
        self.raw.sensor.period_ms * 1e-3
    }

    /// Change one tunable (`Gain`) and re-run the whole validation; on error nothing changes.
    pub fn set_gain(&mut self, gain: Gain, value: f64) -> Result<(), ProfileError> {
        let mut raw = self.raw.clone();
        *gain.slot(&mut raw) = value;
        let checked = raw.validate(&self.source)?;
        *self = checked;
        Ok(())
    }

    pub fn gain(&self, gain: Gain) -> f64 {
        let mut raw = self.raw.clone();
        *gain.slot(&mut raw)
    }

    /// Apply an arbitrary edit to the raw profile and re-validate (used by tools and tests).
    pub fn edited(&self, edit: impl FnOnce(&mut RawProfile)) -> Result<Profile, ProfileError> {
        let mut raw = self.raw.clone();
        edit(&mut raw);
        raw.validate(&self.source)
    }

    /// FNV-1a hash of one section's canonical TOML, hex — stored in models and records so a
    /// mismatch between what a model was trained with and what runs is visible.
    pub fn section_hash(&self, section: &str) -> String {
        let value = toml::Value::try_from(&self.raw).expect("serialisable");
        let text = value
            .get(section)
            .map(|v| toml::to_string(v).unwrap_or_default())
            .unwrap_or_default();
        crate::hashing::fnv1a_hex(text.as_bytes())
    }

    /// Hash of the whole resolved profile.
    pub fn hash(&self) -> String {
        crate::hashing::fnv1a_hex(self.to_toml().as_bytes())
    }
}

/// The values the Gains pane edits live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gain {
    Kx,
    Ky,
    Kz,
    Krx,
    Krz,
    DRef,
    GraspThreshold,
}

impl Gain {
    pub const ALL: [Gain; 7] = [
        Gain::Kx,
        Gain::Ky,
        Gain::Kz,
        Gain::Krx,
        Gain::Krz,
        Gain::DRef,
        Gain::GraspThreshold,
    ];

    /// The profile key, as written in TOML and in error messages.
    pub fn key(self) -> &'static str {
        match self {
            Gain::Kx => "control.kx",
            Gain::Ky => "control.ky",
            Gain::Kz => "control.kz",
            Gain::Krx => "control.krx",
            Gain::Krz => "control.krz",
            Gain::DRef => "control.d_ref_mm",
            Gain::GraspThreshold => "grasp.l2_threshold",
        }
    }

    fn slot(self, raw: &mut RawProfile) -> &mut f64 {
        match self {
            Gain::Kx => &mut raw.control.kx,
            Gain::Ky => &mut raw.control.ky,
            Gain::Kz => &mut raw.control.kz,
            Gain::Krx => &mut raw.control.krx,
            Gain::Krz => &mut raw.control.krz,
            Gain::DRef => &mut raw.control.d_ref_mm,
            Gain::GraspThreshold => &mut raw.grasp.l2_threshold,
        }
    }
}

#[cfg(test)]
mod tests;
