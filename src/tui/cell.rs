//! The cell's rig-side work in the TUI: running a Cell overlay command on the rig worker (every
//! move an [`crate::app::motion`] call, teaching [`crate::app::teach`]), and offering a retract
//! after a rig job ends in a fault or a halt, so the hand is brought out before anything else
//! moves. The overlay's state machine is [`super::cell_state`].

use super::action::Confirm;
use super::app::App;
use super::cell_state::{CellCommand, CellDone};
use super::event::Job;
use crate::app::{AppError, motion, teach};
use crate::profile::Profile;
use crate::rig::Rig;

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
            let text = crate::fsio::read_text(&profile.source, crate::fsio::FileKind::Profile)
                .map_err(AppError::File)?;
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
