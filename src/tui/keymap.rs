//! Keys → [`Action`]s. Depends on the app's mode (question, text input, help, pane) only, so it is
//! tested without a terminal. [`HELP`] lists every binding for the `?` overlay.

use super::app::{Action, App, Pane};
use super::cell_state::CellKey;
use crate::app::motion::JogAxis;
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// (where, keys, what) — the `?` overlay, in this order.
pub const HELP: &[(&str, &str, &str)] = &[
    ("any", "Tab / Shift-Tab", "next / previous pane"),
    ("any", "1 2 3 4 5", "Live, Gains, Capture, Train, Campaign"),
    ("any", "?", "this help (↑↓ PgUp PgDn scroll, Esc closes)"),
    (
        "any",
        "m",
        "messages: every status message whole, newest first",
    ),
    ("any", "Esc", "acknowledge the error banner"),
    ("any", "q / Ctrl-C", "quit: halt the rig, flush records"),
    ("any", "r", "sim: 1× real time / as fast as possible"),
    ("any", "h", "HALT NOW: stop the arm at once, any job"),
    ("any", "R", "retract: up to the approach height, level"),
    ("any", "a", "arm (Cell overlay): jog, gripper, home, teach"),
    (
        "Cell",
        "arrows PgUp/Dn [ ]",
        "jog x, y, z, rz by the step (s cycles it)",
    ),
    ("Cell", "o c H", "open, close the jaws; go home"),
    (
        "Cell",
        "n / Enter / w",
        "next teach point / record it / diff, write",
    ),
    ("Cell", "+ -", "rig.cobotta.ext_speed_pct ±10 %"),
    ("Live", "c", "chart channel (t11…d2, l2)"),
    ("Live", "t", "try one pick with the current gains"),
    ("Live", "z", "clear the attempt marks off the bin map"),
    ("Gains", "Up Down / k j", "select a value"),
    (
        "Gains",
        "Enter / e",
        "type a value (Enter applies, Esc cancels)",
    ),
    ("Gains", "+ -  / Right Left", "nudge one step"),
    ("Gains", "s", "save the profile (asks before overwriting)"),
    (
        "Capture",
        "Space / n",
        "take the chosen sample (or the plan's next)",
    ),
    ("Capture", "b", "class to capture: plan, 0, 1, 2 bolts"),
    ("Capture", "o", "pose to capture: any, 1 … 4"),
    ("Capture", "x / Backspace", "discard the last sample (asks)"),
    ("Capture", "u", "undo the last discard"),
    ("Capture", "p", "10 samples from blind picks (labelled)"),
    ("Capture", "c", "trace channel"),
    (
        "Train",
        "t / Enter",
        "retrain (asks; the old model is kept)",
    ),
    ("Train", "b", "roll the model back to the one before"),
    ("Train", "l", "add the last campaign's picks, retrain"),
    ("Campaign", "n", "number of tasks"),
    ("Campaign", "e", "with / without estimation"),
    ("Campaign", "d", "seed of the next new campaign"),
    (
        "Campaign",
        "c",
        "new, or resume an incomplete record (cycles)",
    ),
    ("Campaign", "s / Enter", "start"),
    ("Campaign", "p / Space", "pause / resume"),
    ("Campaign", "x", "stop after the task in flight"),
    ("Campaign", "l", "real rig: label the newest move-and-stop"),
    (
        "count",
        "0 1 2 / Esc",
        "bolts held (2 = two or more) / skip",
    ),
    (
        "bin",
        "0 1 2 / Enter / Esc",
        "real rig: bolts in the output bin / unverified / skip",
    ),
    ("question", "y / n", "answer (Esc = no)"),
];

/// The keys of the open Cell overlay (the others keep their meaning).
fn cell_key(code: KeyCode) -> Option<CellKey> {
    Some(match code {
        KeyCode::Esc | KeyCode::Char('a') => CellKey::Toggle,
        KeyCode::Left => CellKey::Jog(JogAxis::X, -1),
        KeyCode::Right => CellKey::Jog(JogAxis::X, 1),
        KeyCode::Up => CellKey::Jog(JogAxis::Y, 1),
        KeyCode::Down => CellKey::Jog(JogAxis::Y, -1),
        KeyCode::PageUp => CellKey::Jog(JogAxis::Z, 1),
        KeyCode::PageDown => CellKey::Jog(JogAxis::Z, -1),
        KeyCode::Char('[') => CellKey::Jog(JogAxis::Rz, -1),
        KeyCode::Char(']') => CellKey::Jog(JogAxis::Rz, 1),
        KeyCode::Char('s') => CellKey::NextStep,
        KeyCode::Char('o') => CellKey::Open,
        KeyCode::Char('c') => CellKey::Close,
        KeyCode::Char('H') => CellKey::Home,
        KeyCode::Char('n') => CellKey::NextPoint,
        KeyCode::Enter => CellKey::Record,
        KeyCode::Char('w') => CellKey::Write,
        KeyCode::Char('+') => CellKey::ExtSpeed(1),
        KeyCode::Char('-') => CellKey::ExtSpeed(-1),
        _ => return None,
    })
}

pub fn map_key(app: &App, key: KeyEvent) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && key.code == KeyCode::Char('c') {
        // A second Ctrl-C answers the "quit while busy?" question with yes.
        return Some(match app.confirm {
            Some(super::app::Confirm::QuitWhileBusy) => Action::Confirm(true),
            _ => Action::Quit,
        });
    }
    // Halt now works in every mode but typing (a question, the help, any pane, any job).
    if key.code == KeyCode::Char('h') && app.input.is_none() {
        return Some(Action::HaltNow);
    }
    if app.confirm.is_some() {
        return match key.code {
            KeyCode::Char('y') | KeyCode::Char('Y') => Some(Action::Confirm(true)),
            KeyCode::Char('n') | KeyCode::Char('N') | KeyCode::Esc => Some(Action::Confirm(false)),
            _ => None,
        };
    }
    if let Some(super::app::CountPrompt::Bin { .. }) = app.count_prompt {
        use crate::bin_check::BinAnswer;
        return match key.code {
            KeyCode::Char(c @ '0'..='2') => {
                Some(Action::Bin(BinAnswer::Count(u32::from(c as u8 - b'0'))))
            }
            KeyCode::Enter => Some(Action::Bin(BinAnswer::Accept)),
            KeyCode::Esc => Some(Action::Bin(BinAnswer::Skip)),
            KeyCode::Char('q') => Some(Action::Quit),
            _ => None,
        };
    }
    if app.count_prompt.is_some() {
        return match key.code {
            KeyCode::Char(c @ '0'..='2') => Some(Action::Count(Some(u32::from(c as u8 - b'0')))),
            KeyCode::Esc | KeyCode::Enter => Some(Action::Count(None)),
            KeyCode::Char('q') => Some(Action::Quit),
            _ => None,
        };
    }
    if app.input.is_some() {
        return match key.code {
            KeyCode::Enter => Some(Action::Submit),
            KeyCode::Esc => Some(Action::Cancel),
            KeyCode::Backspace => Some(Action::Backspace),
            KeyCode::Char(c) if !ctrl => Some(Action::Char(c)),
            _ => None,
        };
    }
    if app.help || app.messages_view.is_some() {
        return match key.code {
            KeyCode::Esc if app.messages_view.is_some() => Some(Action::ToggleMessages),
            KeyCode::Char('m') if app.messages_view.is_some() => Some(Action::ToggleMessages),
            KeyCode::Esc | KeyCode::Char('?') => Some(Action::ToggleHelp),
            KeyCode::Char('q') => Some(Action::Quit),
            KeyCode::Up | KeyCode::Char('k') => Some(Action::Scroll(-1)),
            KeyCode::Down | KeyCode::Char('j') => Some(Action::Scroll(1)),
            KeyCode::PageUp => Some(Action::Scroll(-10)),
            KeyCode::PageDown | KeyCode::Char(' ') => Some(Action::Scroll(10)),
            KeyCode::Home => Some(Action::Scroll(i16::MIN)),
            _ => None,
        };
    }
    if app.cell.open
        && let Some(k) = cell_key(key.code)
    {
        return Some(Action::Cell(k));
    }
    let global = match key.code {
        KeyCode::Char('a') => Some(Action::Cell(CellKey::Toggle)),
        KeyCode::Char('q') => Some(Action::Quit),
        KeyCode::Char('?') => Some(Action::ToggleHelp),
        KeyCode::Tab => Some(Action::NextPane),
        KeyCode::BackTab => Some(Action::PrevPane),
        KeyCode::Char(d @ '1'..='5') => Some(Action::Goto(Pane::ALL[(d as u8 - b'1') as usize])),
        KeyCode::Esc => Some(Action::Cancel),
        KeyCode::Char('r') => Some(Action::TogglePace),
        KeyCode::Char('R') => Some(Action::Retract),
        KeyCode::Char('m') => Some(Action::ToggleMessages),
        _ => None,
    };
    if global.is_some() {
        return global;
    }
    match app.pane {
        Pane::Live => match key.code {
            KeyCode::Char('c') => Some(Action::CycleChannel),
            KeyCode::Char('t') => Some(Action::TryPick),
            KeyCode::Char('z') => Some(Action::ClearMarks),
            KeyCode::Char('o') => Some(Action::OpenRig),
            _ => None,
        },
        Pane::Gains => match key.code {
            KeyCode::Up | KeyCode::Char('k') => Some(Action::Up),
            KeyCode::Down | KeyCode::Char('j') => Some(Action::Down),
            KeyCode::Enter | KeyCode::Char('e') => Some(Action::Edit),
            KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Right => Some(Action::Nudge(1)),
            KeyCode::Char('-') | KeyCode::Left => Some(Action::Nudge(-1)),
            KeyCode::Char('s') => Some(Action::SaveProfile),
            _ => None,
        },
        Pane::Capture => match key.code {
            KeyCode::Char(' ') | KeyCode::Char('n') => Some(Action::CaptureNext),
            KeyCode::Char('x') | KeyCode::Backspace => Some(Action::CaptureDiscard),
            KeyCode::Char('u') => Some(Action::UndoDiscard),
            KeyCode::Char('p') => Some(Action::CapturePicks),
            KeyCode::Char('c') => Some(Action::CycleChannel),
            KeyCode::Char('b') => Some(Action::CaptureClass),
            KeyCode::Char('o') => Some(Action::CapturePose),
            _ => None,
        },
        Pane::Train => match key.code {
            KeyCode::Char('t') | KeyCode::Enter => Some(Action::Retrain),
            KeyCode::Char('l') => Some(Action::RetrainFromCampaign),
            KeyCode::Char('b') => Some(Action::RollbackModel),
            _ => None,
        },
        Pane::Campaign => match key.code {
            KeyCode::Char('n') => Some(Action::CampaignSetTrials),
            KeyCode::Char('e') => Some(Action::CampaignToggleEstimation),
            KeyCode::Char('s') | KeyCode::Enter => Some(Action::CampaignStart),
            KeyCode::Char('p') | KeyCode::Char(' ') => Some(Action::CampaignPause),
            KeyCode::Char('x') => Some(Action::CampaignStop),
            KeyCode::Char('l') => Some(Action::LabelAttempt),
            KeyCode::Char('d') => Some(Action::CampaignSetSeed),
            KeyCode::Char('c') => Some(Action::CampaignCycleResume),
            _ => None,
        },
    }
}
