//! Teach the cell from the arm: the technician brings the hand to a point and records it — the
//! pick bin's inner corners at the rim (two opposite ones, and a third along its x wall when it is
//! turned), its floor (a guarded slow descent that stops on the first contact the sensors read),
//! the output bin likewise, and home — then the taught values are written into a new profile
//! ([`write`](mod@write)), each commented `# taught <date>`, with the workspace box grown around them
//! ([`geometry::grown_box`]) on request. The points themselves are kept in a points file beside
//! the new profile, so a teach can be done one step at a time (`ffpick teach --corner1` …) or from
//! a whole file (`--points`).

pub mod geometry;
pub mod write;

use super::{AppError, motion};
use crate::control::Seating;
use crate::motion::move_linear_until;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::Rig;
use crate::safety::Limits;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Speed of the floor descent, mm/s: slow enough that the first contact is read within a few
/// hundredths of a millimetre (assumption).
pub const FLOOR_DESCENT_MM_S: f64 = 5.0;
/// Deepest a floor descent goes below where it starts, mm.
pub const FLOOR_DESCENT_MAX_MM: f64 = 80.0;

/// One point to teach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Step {
    Corner1,
    Corner2,
    Corner3,
    Floor,
    OutputCorner1,
    OutputCorner2,
    OutputCorner3,
    OutputFloor,
    Home,
}

impl Step {
    pub const ALL: [Step; 9] = [
        Step::Corner1,
        Step::Corner2,
        Step::Corner3,
        Step::Floor,
        Step::OutputCorner1,
        Step::OutputCorner2,
        Step::OutputCorner3,
        Step::OutputFloor,
        Step::Home,
    ];

    /// The name in points files and on the command line (`--corner1`).
    pub fn name(self) -> &'static str {
        match self {
            Step::Corner1 => "corner1",
            Step::Corner2 => "corner2",
            Step::Corner3 => "corner3",
            Step::Floor => "floor",
            Step::OutputCorner1 => "output-corner1",
            Step::OutputCorner2 => "output-corner2",
            Step::OutputCorner3 => "output-corner3",
            Step::OutputFloor => "output-floor",
            Step::Home => "home",
        }
    }

    /// What the technician does before recording it.
    pub fn prompt(self) -> &'static str {
        match self {
            Step::Corner1 | Step::OutputCorner1 => {
                "jaws closed, hand turned like the bin: tips in one inner corner, bottoms at the rim"
            }
            Step::Corner2 | Step::OutputCorner2 => "the same in the diagonally opposite corner",
            Step::Corner3 | Step::OutputCorner3 => {
                "turned bin only: the corner next to corner 1 along the bin's x (its long wall)"
            }
            Step::Floor | Step::OutputFloor => {
                "hand over a bare spot of the empty bin: it descends slowly until the tips touch"
            }
            Step::Home => "hand where it should rest between jobs",
        }
    }

    pub fn descends(self) -> bool {
        matches!(self, Step::Floor | Step::OutputFloor)
    }
}

/// Taught points (hand poses: x, y, z mm, rx, ry, rz °), as kept in a points file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Points {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner1: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner2: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner3: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_corner1: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_corner2: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_corner3: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_floor: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<[f64; 6]>,
}

fn to_arr(p: Pose) -> [f64; 6] {
    // + 0.0 writes -0.0 as 0.0.
    let r = |v: f64| (v * 1000.0).round() / 1000.0 + 0.0;
    [r(p.x), r(p.y), r(p.z), r(p.rx), r(p.ry), r(p.rz)]
}

impl Points {
    fn slot(&mut self, s: Step) -> &mut Option<[f64; 6]> {
        match s {
            Step::Corner1 => &mut self.corner1,
            Step::Corner2 => &mut self.corner2,
            Step::Corner3 => &mut self.corner3,
            Step::Floor => &mut self.floor,
            Step::OutputCorner1 => &mut self.output_corner1,
            Step::OutputCorner2 => &mut self.output_corner2,
            Step::OutputCorner3 => &mut self.output_corner3,
            Step::OutputFloor => &mut self.output_floor,
            Step::Home => &mut self.home,
        }
    }

    pub fn get(&self, s: Step) -> Option<Pose> {
        self.clone().slot(s).and_then(|a| Pose::from_slice(&a))
    }

    pub fn set(&mut self, s: Step, p: Pose) {
        *self.slot(s) = Some(to_arr(p));
    }

    /// Read a points file; a missing file is no points yet.
    pub fn load(path: &Path) -> Result<Points, AppError> {
        match crate::fsio::read_text(path, crate::fsio::FileKind::Profile) {
            Ok(text) => toml::from_str(&text).map_err(|e| {
                AppError::File(crate::fsio::FileError::refused(
                    path.display().to_string(),
                    format!("not a points file: {}", e.message()),
                ))
            }),
            Err(e) if e.error.kind() == std::io::ErrorKind::NotFound => Ok(Points::default()),
            Err(e) => Err(AppError::File(e)),
        }
    }

    pub fn save(&self, path: &Path) -> Result<(), AppError> {
        let text = format!(
            "# ffpick teach points: hand poses [x, y, z mm, rx, ry, rz °] in the base frame\n{}",
            toml::to_string(self).unwrap_or_default()
        );
        std::fs::write(path, text).map_err(|e| AppError::io(path, e))
    }
}

/// The points file kept beside a taught profile (`cell.toml` → `cell.points.toml`).
pub fn points_path(out: &Path) -> PathBuf {
    out.with_extension("points.toml")
}

/// Record `step` from the arm: the hand pose as it is, or for a floor the pose of the first
/// contact of a slow descent (the hand goes back up to where it started after).
pub fn record(rig: &mut dyn Rig, profile: &Profile, step: Step) -> Result<Pose, AppError> {
    if step.descends() {
        return descend_to_contact(rig, profile);
    }
    Ok(rig.pose())
}

/// Down from where the hand is at [`FLOOR_DESCENT_MM_S`] until either sheet reads a load (the
/// pipeline's `control.load_margin_mm` above rest); the floor is the hand's height there plus
/// what the sheet was already pressed. Back up to the start after.
pub fn descend_to_contact(rig: &mut dyn Rig, profile: &Profile) -> Result<Pose, AppError> {
    let from = rig.pose();
    let lim = Limits::from_profile(profile);
    let bottom = Pose {
        z: (from.z - FLOOR_DESCENT_MAX_MM).max(lim.workspace_min_mm[2]),
        ..from
    };
    lim.check_target(&bottom)?;
    let rest = profile.sensor().depression_rest_mm;
    let k = profile.control();
    let mut contact: Option<Pose> = None;
    let mut stop = |s: &crate::sensor::Sample, r: &dyn Rig| {
        if contact.is_none() && Seating::of(s, k, rest).loaded.iter().any(|l| *l) {
            let pressed = s.fingers.iter().map(|f| f.d - rest).fold(0.0, f64::max);
            contact = Some(Pose {
                z: r.pose().z + pressed,
                ..r.pose()
            });
        }
        contact.is_some()
    };
    let v = FLOOR_DESCENT_MM_S;
    let (at, _) = move_linear_until(
        rig,
        from,
        bottom,
        v,
        v * 10.0,
        profile.period_s(),
        &mut stop,
    )?;
    let _ = at;
    let here = rig.pose();
    motion::follow(rig, profile, &[from], motion::jog_speed(profile))?;
    let clipped = bottom.z <= lim.workspace_min_mm[2];
    contact.ok_or_else(|| AppError::File(crate::fsio::FileError::refused(
        "teach",
        if clipped {
            format!(
                "no contact down to the workspace box's floor, z {:.1} mm (safety.workspace_min_mm; \
                 the hand stopped at {here}): lower it to find a deeper bin floor",
                bottom.z
            )
        } else {
            format!(
                "no contact down to z {:.1} mm (the hand stopped at {here}): is the bin under the \
                 hand?",
                bottom.z
            )
        },
    )))
}

/// `base` with what `pts` teach: the bins (from their corners and floors), home, and, with
/// `grow_box`, the workspace box grown around all of it. Validated.
pub fn taught(base: &Profile, pts: &Points, grow_box: bool) -> Result<Profile, AppError> {
    let tip = base.finger().tip_size_mm;
    let tip = [tip[0], tip[1]];
    let bin = |old: &crate::profile::BinSection, c: [Step; 3], floor: Step| {
        let fz = pts.get(floor).map(|p| p.z);
        match (pts.get(c[0]), pts.get(c[1])) {
            (Some(a), Some(b)) => geometry::bin_from_corners(old, tip, a, b, pts.get(c[2]), fz),
            _ => fz.map_or(old.clone(), |z| geometry::bin_with_floor(old, z)),
        }
    };
    let pick = bin(
        &base.rig().bin,
        [Step::Corner1, Step::Corner2, Step::Corner3],
        Step::Floor,
    );
    let out = bin(
        &base.rig().output_bin,
        [
            Step::OutputCorner1,
            Step::OutputCorner2,
            Step::OutputCorner3,
        ],
        Step::OutputFloor,
    );
    let home = pts.get(Step::Home);
    let mut p = base.edited(|r| {
        r.rig.bin = pick;
        r.rig.output_bin = out;
        if let Some(h) = home {
            let cell = r.cell.get_or_insert_with(Default::default);
            cell.home_mm = Some([h.x, h.y, h.z]);
            cell.home_rz_deg = Some(h.rz);
        }
    })?;
    if grow_box {
        let (lo, hi) = geometry::grown_box(&p);
        p = p.edited(|r| {
            r.safety.workspace_min_mm = lo;
            r.safety.workspace_max_mm = hi;
        })?;
    }
    Ok(p)
}

/// A taught profile ready to be shown and written.
#[derive(Debug, Clone)]
pub struct Proposal {
    pub profile: Profile,
    /// The new profile's text: the base's, taught keys edited.
    pub text: String,
    /// [`write::diff`] of the base's text → `text`.
    pub diff: String,
    /// What does not fit the new workspace box ([`geometry::misfits`]); empty when all fits.
    pub misfits: Vec<String>,
}

/// What `pts` make of `base` (whose file text is `base_text`), written `# taught {date}`.
pub fn propose(
    base: &Profile,
    base_text: &str,
    pts: &Points,
    grow_box: bool,
    date: &str,
) -> Result<Proposal, AppError> {
    let new = taught(base, pts, grow_box)?;
    let text = write::edit_text(base_text, base, &new, date)?;
    let profile = Profile::from_toml(&text, &base.source)?;
    Ok(Proposal {
        diff: write::diff(base_text, &text),
        misfits: geometry::misfits(&profile),
        profile,
        text,
    })
}

/// Today's date for `# taught` comments (`SOURCE_DATE_EPOCH` fixes it, as for labels).
pub fn today() -> String {
    crate::clock::label_timestamp()[..10].to_string()
}
