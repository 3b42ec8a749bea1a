//! The cell in the TUI: halt now (any pane, any job), retract (offered after a rig job ends in a
//! fault or a halt, so the hand is brought out before anything else moves), and the Cell overlay
//! (`m`): jog by a chosen step, open and close the jaws, go home, teach the cell point by point,
//! write the taught profile after showing its diff, and set `rig.cobotta.ext_speed_pct`. Every
//! move is an [`crate::app::motion`] call on the rig worker; teaching is [`crate::app::teach`].

use super::action::{Command, Confirm};
use super::app::App;
use super::event::Job;
use crate::app::motion::{Jog, JogAxis, STEPS_DEG, STEPS_MM};
use crate::app::teach::{self, Points, Step};
use crate::app::{AppError, motion};
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::Rig;
use std::path::{Path, PathBuf};

/// Halt the arm now (the rig watches the flag on its own cycle, so this does not wait for the
/// busy worker) and offer a retract.
pub fn halt_now(app: &mut App) {
    app.control.halt_now();
    tracing::warn!("ui: halt now");
    app.error("HALTED: the arm stopped at once; R retracts it");
}

/// Queue a retract for the rig worker (refused while another rig job runs).
pub fn retract(app: &mut App) {
    if app.rig_busy() {
        app.error("the rig is busy: halt it first (h), then retract (R)");
        return;
    }
    app.outbox.push(Command::Cell(CellCommand::Retract));
    app.notice("retracting: straight up to the approach height, then level…");
}

/// How the rig's errors read ([`crate::rig::RigError`]'s messages, perhaps behind "task 3: "): a
/// job that failed with one stopped the arm wherever it was.
const RIG_FAULTS: [&str; 7] = [
    "sensor link:",
    "sensor watchdog:",
    "robot:",
    "command refused:",
    "stopped by the operator",
    "halted by the operator",
    "simulation:",
];

/// A rig job that failed on the rig may have left the hand in the pile or tilted: ask to retract
/// before anything else moves. A job refused before it moved (no model, …) asks nothing.
pub fn offer_retract(app: &mut App, job: Job, error: &str) {
    let moving = matches!(job, Job::Capture | Job::Try | Job::Campaign | Job::Cell);
    if moving && app.confirm.is_none() && RIG_FAULTS.iter().any(|f| error.contains(f)) {
        app.confirm = Some(Confirm::Retract);
    }
}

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

/// Where the taught profile goes: `<stem>-taught.toml` beside the source.
pub fn taught_path(source: &Path) -> PathBuf {
    let stem = source
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("profile");
    source.with_file_name(format!("{stem}-taught.toml"))
}

/// Apply a key of the open overlay.
pub fn update(app: &mut App, key: CellKey) {
    if key == CellKey::Write && app.cell.proposal.is_some() {
        app.confirm = Some(Confirm::WriteTaught(taught_path(&app.profile.source)));
        return;
    }
    let c = &mut app.cell;
    let cmd = match key {
        CellKey::Toggle => {
            c.open = !c.open;
            return;
        }
        CellKey::NextStep => {
            c.step = (c.step + 1) % STEPS_MM.len();
            let text = format!("jog step {} mm / {}°", c.step_mm(), c.step_deg());
            return app.notice(text);
        }
        CellKey::NextPoint => {
            c.point = (c.point + 1) % Step::ALL.len();
            let s = c.point();
            return app.notice(format!("teach {}: {}", s.name(), s.prompt()));
        }
        CellKey::ExtSpeed(d) => return ext_speed(app, d),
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
    if app.rig_busy() || app.cell.busy {
        return app.error("the rig is busy: wait, or halt it (h)");
    }
    app.cell.busy = true;
    app.outbox.push(Command::Cell(cmd));
}

/// The answer to "write the taught profile?".
pub fn confirm_write(app: &mut App, out: PathBuf) {
    if let Some((text, _)) = app.cell.proposal.take() {
        app.cell.busy = true;
        app.outbox
            .push(Command::Cell(CellCommand::Write { text, out }));
    }
}

fn ext_speed(app: &mut App, d: i8) {
    let r = app.profile.edited(|r| {
        if let Some(c) = r.rig.cobotta.as_mut() {
            c.ext_speed_pct = c
                .ext_speed_pct
                .map(|v| (v + 10.0 * f64::from(d)).clamp(10.0, 100.0));
        }
    });
    match (r, app.profile.rig().cobotta.is_some()) {
        (Ok(p), true) => {
            let pct = p.rig().cobotta.as_ref().map_or(0.0, |c| c.ext_speed_pct[0]);
            app.profile = p.clone();
            app.live_profile.set(p);
            app.gains.unsaved = true;
            app.notice(format!(
                "rig.cobotta.ext_speed_pct {pct:.0} % (sent at the next connect; s on Gains saves)"
            ));
        }
        (_, false) => {
            app.error("ext_speed_pct is a COBOTTA setting; this profile has no [rig.cobotta]")
        }
        (Err(e), _) => app.error(e.to_string()),
    }
}

/// Run a cell command on the rig worker's rig.
pub fn run(rig: &mut dyn Rig, profile: &Profile, cmd: CellCommand) -> Result<CellDone, AppError> {
    Ok(match cmd {
        CellCommand::Jog(j) => CellDone::Moved(motion::jog(rig, profile, j)?.to),
        CellCommand::Open => {
            motion::open(rig, profile)?;
            CellDone::Jaws(rig.jaw_width())
        }
        CellCommand::Close => {
            motion::close(rig, profile)?;
            CellDone::Jaws(rig.jaw_width())
        }
        CellCommand::Home => CellDone::Moved(motion::home(rig, profile)?.to),
        CellCommand::Retract => CellDone::Moved(motion::retract(rig, profile)?.to),
        CellCommand::Record(s) => CellDone::Recorded(s, teach::record(rig, profile, s)?),
        CellCommand::Propose(points) => {
            let text = std::fs::read_to_string(&profile.source)
                .map_err(|e| AppError::io(&profile.source, e))?;
            let p = teach::propose(profile, &text, &points, true, &teach::today())?;
            CellDone::Proposal {
                text: p.text,
                diff: p.diff,
                misfits: p.misfits,
            }
        }
        CellCommand::Write { text, out } => {
            teach::write::save(&out, &text)?;
            CellDone::Written(out)
        }
    })
}

/// A cell job's report.
pub fn apply(app: &mut App, done: CellDone) {
    app.cell.busy = false;
    match done {
        CellDone::Moved(p) => app.notice(format!("hand at {p}")),
        CellDone::Jaws(w) => app.notice(format!("jaws at {w:.1} mm")),
        CellDone::Recorded(s, p) => {
            app.cell.points.set(s, p);
            app.cell.proposal = None;
            app.notice(format!("{}: {p} (w shows the taught profile)", s.name()));
        }
        CellDone::Proposal {
            text,
            diff,
            misfits,
        } => {
            let lines = diff.lines().filter(|l| l.starts_with('+')).count();
            app.cell.proposal = Some((text, diff));
            match misfits.first() {
                Some(m) => app.error(format!("workspace: {m}")),
                None => app.notice(format!("{lines} taught line(s); w again writes them")),
            }
        }
        CellDone::Written(out) => {
            app.notice(format!("wrote {} (it passes ffpick check)", out.display()))
        }
    }
}
