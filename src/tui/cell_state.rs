//! The Cell overlay's state machine, pure: keys in, the rig worker's command and what to tell the
//! technician out; the worker's reports applied. No `App`, no I/O — `app::update` applies the
//! [`CellOutcome`], the rig worker runs the [`CellCommand`].

use crate::app::motion::{Jog, JogAxis, STEPS_DEG, STEPS_MM};
use crate::app::teach::{Points, Step};
use crate::pose::Pose;
use crate::profile::Profile;
use std::path::{Path, PathBuf};

/// The Cell overlay's state.
#[derive(Debug, Clone, Default)]
pub struct CellState {
    pub open: bool,
    /// Index into [`STEPS_MM`] (rz jogs 1° for the two small steps, 5° for the large one).
    pub step: usize,
    /// Index into [`Step::ALL`]: the point Enter records.
    pub point: usize,
    pub points: Points,
    /// The taught profile's text and diff, shown until written or discarded.
    pub proposal: Option<(String, String)>,
    /// A cell job runs on the rig worker.
    pub busy: bool,
}

impl CellState {
    pub fn step_mm(&self) -> f64 {
        STEPS_MM[self.step.min(STEPS_MM.len() - 1)]
    }
    pub fn step_deg(&self) -> f64 {
        if self.step + 1 >= STEPS_MM.len() {
            STEPS_DEG[1]
        } else {
            STEPS_DEG[0]
        }
    }
    pub fn point(&self) -> Step {
        Step::ALL[self.point % Step::ALL.len()]
    }
}

/// Keys of the open Cell overlay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CellKey {
    Toggle,
    /// Jog one step along an axis, + or − (the sign).
    Jog(JogAxis, i8),
    NextStep,
    Open,
    Close,
    Home,
    NextPoint,
    Record,
    Write,
    /// `rig.cobotta.ext_speed_pct` up or down by 10 points.
    ExtSpeed(i8),
}

/// Work for the rig worker.
#[derive(Debug, Clone, PartialEq)]
pub enum CellCommand {
    Jog(Jog),
    Open,
    Close,
    Home,
    Retract,
    Record(Step),
    /// Make the taught profile from `points` (its text and diff).
    Propose(Box<Points>),
    /// Write `text` to `out`.
    Write {
        text: String,
        out: PathBuf,
    },
}

/// What a cell job reports back.
#[derive(Debug, Clone, PartialEq)]
pub enum CellDone {
    Moved(Pose),
    Recorded(Step, Pose),
    Proposal {
        text: String,
        diff: String,
        misfits: Vec<String>,
    },
    Written(PathBuf),
    Jaws(f64),
}

/// What `app::update` does with a key's or a report's result.
#[derive(Debug, Clone, Default)]
pub struct CellOutcome {
    pub command: Option<CellCommand>,
    pub notice: Option<String>,
    pub error: Option<String>,
    /// Ask "write the taught profile to this file?".
    pub confirm_write: Option<PathBuf>,
    /// The edited profile to publish (ext speed).
    pub profile: Option<Profile>,
}

impl CellOutcome {
    fn notice(s: impl Into<String>) -> CellOutcome {
        CellOutcome {
            notice: Some(s.into()),
            ..Default::default()
        }
    }
    fn error(s: impl Into<String>) -> CellOutcome {
        CellOutcome {
            error: Some(s.into()),
            ..Default::default()
        }
    }
}

/// Where the taught profile goes: `<stem>-taught.toml` beside the source.
pub fn taught_path(source: &Path) -> PathBuf {
    let stem = source
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("profile");
    source.with_file_name(format!("{stem}-taught.toml"))
}

/// Apply a key of the open overlay (`rig_busy`: another rig job runs).
pub fn update(c: &mut CellState, profile: &Profile, rig_busy: bool, key: CellKey) -> CellOutcome {
    let cmd = match key {
        CellKey::Toggle => {
            c.open = !c.open;
            return CellOutcome::default();
        }
        CellKey::NextStep => {
            c.step = (c.step + 1) % STEPS_MM.len();
            return CellOutcome::notice(format!("jog step {} mm / {}°", c.step_mm(), c.step_deg()));
        }
        CellKey::NextPoint => {
            c.point = (c.point + 1) % Step::ALL.len();
            let s = c.point();
            return CellOutcome::notice(format!("teach {}: {}", s.name(), s.prompt()));
        }
        CellKey::ExtSpeed(d) => return ext_speed(profile, d),
        CellKey::Write if c.proposal.is_some() => {
            return CellOutcome {
                confirm_write: Some(taught_path(&profile.source)),
                ..Default::default()
            };
        }
        CellKey::Write => CellCommand::Propose(Box::new(c.points.clone())),
        CellKey::Jog(axis, sign) => {
            let amount = match axis {
                JogAxis::Rz => c.step_deg(),
                _ => c.step_mm(),
            } * f64::from(sign);
            CellCommand::Jog(Jog { axis, amount })
        }
        CellKey::Open => CellCommand::Open,
        CellKey::Close => CellCommand::Close,
        CellKey::Home => CellCommand::Home,
        CellKey::Record => CellCommand::Record(c.point()),
    };
    if rig_busy || c.busy {
        return CellOutcome::error("the rig is busy: wait, or halt it (h)");
    }
    c.busy = true;
    CellOutcome {
        command: Some(cmd),
        ..Default::default()
    }
}

/// The answer yes to "write the taught profile?": the worker's write.
pub fn confirm_write(c: &mut CellState, out: PathBuf) -> Option<CellCommand> {
    let (text, _) = c.proposal.take()?;
    c.busy = true;
    Some(CellCommand::Write { text, out })
}

fn ext_speed(profile: &Profile, d: i8) -> CellOutcome {
    if profile.rig().cobotta.is_none() {
        return CellOutcome::error(
            "ext_speed_pct is a COBOTTA setting; this profile has no [rig.cobotta]",
        );
    }
    let step = |v: f64| (v + 10.0 * f64::from(d)).clamp(10.0, 100.0);
    match profile.edited(|r| {
        if let Some(c) = r.rig.cobotta.as_mut() {
            c.ext_speed_pct = c.ext_speed_pct.map(step);
        }
    }) {
        Ok(p) => {
            let pct = p.rig().cobotta.as_ref().map_or(0.0, |c| c.ext_speed_pct[0]);
            CellOutcome {
                notice: Some(format!(
                    "rig.cobotta.ext_speed_pct {pct:.0} % (sent at the next connect; s on Gains saves)"
                )),
                profile: Some(p),
                ..Default::default()
            }
        }
        Err(e) => CellOutcome::error(e.to_string()),
    }
}

/// A cell job's report.
pub fn apply(c: &mut CellState, done: CellDone) -> CellOutcome {
    c.busy = false;
    match done {
        CellDone::Moved(p) => CellOutcome::notice(format!("hand at {p}")),
        CellDone::Jaws(w) => CellOutcome::notice(format!("jaws at {w:.1} mm")),
        CellDone::Recorded(s, p) => {
            c.points.set(s, p);
            c.proposal = None;
            CellOutcome::notice(format!("{}: {p} (w shows the taught profile)", s.name()))
        }
        CellDone::Proposal {
            text,
            diff,
            misfits,
        } => {
            let lines = diff.lines().filter(|l| l.starts_with('+')).count();
            c.proposal = Some((text, diff));
            match misfits.first() {
                Some(m) => CellOutcome::error(format!("workspace: {m}")),
                None => CellOutcome::notice(format!("{lines} taught line(s); w again writes them")),
            }
        }
        CellDone::Written(out) => {
            CellOutcome::notice(format!("wrote {} (it passes ffpick check)", out.display()))
        }
    }
}
