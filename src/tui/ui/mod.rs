//! Drawing: reads the [`App`], writes a frame, changes nothing.

mod binmap;
mod campaign;
mod capture;
mod cell;
mod gains;
mod help;
mod live;
mod messages;
mod train;
pub mod widgets;

use super::app::{App, InputTarget, Pane, Status};
use crate::profile::RigKind;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

/// The smallest terminal every pane is laid out for.
pub const MIN_SIZE: (u16, u16) = (80, 24);

pub fn draw(f: &mut Frame, app: &App) {
    let (w, h) = (f.area().width, f.area().height);
    if w < MIN_SIZE.0 || h < MIN_SIZE.1 {
        return too_small(f, app);
    }
    let banner_h = u16::from(app.messages.banner.is_some());
    let [tabs, body, banner, prompt, status] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(8),
        Constraint::Length(banner_h),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(f.area());
    draw_tabs(f, tabs, app);
    match app.pane {
        Pane::Live => live::draw(f, body, app),
        Pane::Gains => gains::draw(f, body, app),
        Pane::Capture => capture::draw(f, body, app),
        Pane::Train => train::draw(f, body, app),
        Pane::Campaign => campaign::draw(f, body, app),
    }
    draw_banner(f, banner, app);
    draw_prompt(f, prompt, app);
    draw_status(f, status, app);
    if app.cell.open {
        cell::draw(f, f.area(), app);
    }
    if app.help {
        help::draw(f, f.area(), app);
    }
    if let Some(at) = app.messages_view {
        messages::draw(f, f.area(), app, at);
    }
    if let Some(p) = &app.count_prompt {
        draw_question(f, p.question(), " Count ");
    }
    if let Some(c) = &app.confirm {
        draw_question(f, c.question(), " Confirm ");
    }
}

/// Below 80×24 the panes would be empty boxes: say so, and still show the newest message whole.
fn too_small(f: &mut Frame, app: &App) {
    let a = f.area();
    let mut lines = vec![
        Line::from(Span::styled(
            format!(
                "terminal too small ({}×{}, needs {}×{})",
                a.width, a.height, MIN_SIZE.0, MIN_SIZE.1
            ),
            Style::default().add_modifier(Modifier::BOLD),
        )),
        Line::from("enlarge the window; q quits (the rig is halted first)"),
        Line::from(""),
    ];
    if let Some(m) = app.messages.newest_first().next() {
        lines.push(Line::from(format!(
            "{} {} {}",
            m.at,
            m.level.label(),
            m.text
        )));
    }
    f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), a);
}

/// The unacknowledged error, on one line; `m` shows it whole.
fn draw_banner(f: &mut Frame, area: Rect, app: &App) {
    let Some(m) = &app.messages.banner else {
        return;
    };
    let text = widgets::fit(
        &format!(" ERROR {}", m.text),
        area.width as usize,
        " … [m whole · Esc ok]",
        " [Esc ok]",
    );
    f.render_widget(
        Paragraph::new(Span::styled(
            text,
            Style::default().add_modifier(Modifier::REVERSED | Modifier::BOLD),
        )),
        area,
    );
}

/// A question in a box in the middle of the screen.
fn draw_question(f: &mut Frame, q: String, title: &str) {
    let n = q.chars().count() as u16;
    let w = (n + 4).min(f.area().width);
    // Wrapped whole: a long question gets more lines, never a cut.
    let h = (n.div_ceil(w.saturating_sub(4).max(1)) + 3).min(f.area().height);
    let area = f
        .area()
        .centered(Constraint::Length(w), Constraint::Length(h));
    f.render_widget(Clear, area);
    f.render_widget(
        Paragraph::new(q)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(title)),
        area,
    );
}

fn draw_tabs(f: &mut Frame, area: Rect, app: &App) {
    let mut spans = vec![Span::styled(
        " ffpick ",
        Style::default().add_modifier(Modifier::BOLD),
    )];
    for (i, p) in Pane::ALL.iter().enumerate() {
        let label = format!("{} {}", i + 1, p.title());
        if *p == app.pane {
            // Brackets, not only the reverse video, mark the open pane.
            spans.push(Span::styled(
                format!("[{label}]"),
                Style::default().add_modifier(Modifier::REVERSED | Modifier::BOLD),
            ));
        } else {
            spans.push(Span::raw(format!(" {label} ")));
        }
    }
    spans.push(Span::raw("  ? help · q quit"));
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

fn draw_prompt(f: &mut Frame, area: Rect, app: &App) {
    let line = match &app.input {
        Some(input) => {
            let what = match &input.target {
                InputTarget::Key(k) => k.clone(),
                InputTarget::SavePath => "save profile to".to_string(),
                InputTarget::Trials => "campaign tasks".to_string(),
                InputTarget::Seed => "campaign seed".to_string(),
            };
            Line::from(vec![
                Span::styled(
                    format!(" {what}: "),
                    Style::default().add_modifier(Modifier::BOLD),
                ),
                Span::raw(format!("{}_", input.buffer)),
                Span::raw("   (Enter apply, Esc cancel)"),
            ])
        }
        None => Line::from(Span::raw(widgets::fit(
            &hint(app),
            area.width as usize,
            "…",
            "",
        ))),
    };
    f.render_widget(Paragraph::new(line), area);
}

/// The keys of the open pane that work on this rig, in one line.
fn hint(app: &App) -> String {
    let sim = app.profile.rig().kind == RigKind::Sim;
    // Keys that move the arm are not offered when the rig did not open.
    let rig = app.rig.as_deref() != Some("no rig");
    let keys: &[(&str, bool)] = match app.pane {
        Pane::Live => &[
            ("t try a pick", rig),
            ("c channel", true),
            ("z clear marks", true),
            ("r 1×/max speed", sim),
        ],
        Pane::Gains => &[
            ("↑↓ select", true),
            ("Enter type", true),
            ("+/- nudge", true),
            ("s save", true),
        ],
        Pane::Capture => &[
            ("Space capture", rig),
            ("b/o class/pose", rig),
            ("x discard", true),
            ("p picks", rig),
            ("c channel", true),
        ],
        Pane::Train => &[("t retrain", true), ("l add last campaign", true)],
        Pane::Campaign => &[
            ("n tasks", true),
            ("e est", true),
            ("d seed", true),
            ("c resume", true),
            ("s start", rig),
            ("p pause", rig),
            ("x stop", rig),
            ("l label", !sim),
        ],
    };
    let mut parts: Vec<&str> = keys.iter().filter(|(_, on)| *on).map(|(k, _)| *k).collect();
    // `? help` and `q quit` stand in the tab bar.
    parts.push(if rig {
        "m messages"
    } else {
        "m messages (no rig: why)"
    });
    format!(" {}", parts.join(" · "))
}

fn draw_status(f: &mut Frame, area: Rect, app: &App) {
    let rig = app.rig.as_deref().unwrap_or("rig: opening…");
    let rig = match super::pacing::label(app) {
        Some(pace) => format!("{pace} · {rig}"),
        None => rig.to_string(),
    };
    let rig_w = (rig.chars().count() as u16 + 2).min(area.width / 2);
    let [left, right] =
        Layout::horizontal([Constraint::Min(10), Constraint::Length(rig_w)]).areas(area);
    let text = match &app.status {
        Some(Status::Error(e)) => format!(" ERROR {e}"),
        Some(Status::Notice(n)) => format!(" {n}"),
        None => " ready".to_string(),
    };
    // A cut message says where to read it whole.
    let text = widgets::fit(&text, left.width as usize, " … (m)", "");
    f.render_widget(Paragraph::new(Span::raw(text)), left);
    f.render_widget(
        Paragraph::new(Span::styled(
            widgets::fit(&format!("{rig} "), right.width as usize, "… ", ""),
            Style::default().add_modifier(Modifier::DIM),
        ))
        .alignment(ratatui::layout::Alignment::Right),
        right,
    );
}
