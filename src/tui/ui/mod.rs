//! Drawing: reads the [`App`], writes a frame, changes nothing.

mod binmap;
mod campaign;
mod capture;
mod cell;
mod gains;
mod help;
mod live;
mod train;
pub mod widgets;

use super::app::{App, InputTarget, Pane, Status};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

pub fn draw(f: &mut Frame, app: &App) {
    let [tabs, body, prompt, status] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(8),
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
    draw_prompt(f, prompt, app);
    draw_status(f, status, app);
    if app.cell.open {
        cell::draw(f, f.area(), app);
    }
    if app.help {
        help::draw(f, f.area());
    }
    if let Some(p) = &app.count_prompt {
        draw_question(f, p.question(), " Count ");
    }
    if let Some(c) = &app.confirm {
        draw_question(f, c.question(), " Confirm ");
    }
}

/// A question in a box in the middle of the screen.
fn draw_question(f: &mut Frame, q: String, title: &str) {
    let w = (q.chars().count() as u16 + 4).min(f.area().width);
    let area = f
        .area()
        .centered(Constraint::Length(w), Constraint::Length(3));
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
    spans.push(Span::raw("  ? help"));
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

fn draw_prompt(f: &mut Frame, area: Rect, app: &App) {
    let line = match &app.input {
        Some(input) => {
            let what = match &input.target {
                InputTarget::Gain(g) => g.key().to_string(),
                InputTarget::SavePath => "save profile to".to_string(),
                InputTarget::Trials => "campaign tasks".to_string(),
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
        None => Line::from(Span::raw(hint(app))),
    };
    f.render_widget(Paragraph::new(line), area);
}

/// The keys of the open pane, in one line.
fn hint(app: &App) -> &'static str {
    match app.pane {
        Pane::Live => " t try one pick · c chart channel · r 1×/max speed · Tab next pane · q quit",
        Pane::Gains => " ↑↓ select · Enter type · +/- nudge · s save · q quit",
        Pane::Capture => " Space next sample · x discard last · c channel · q quit",
        Pane::Train => " t retrain (background) · q quit",
        Pane::Campaign => " n tasks · e estimation · s start · p pause · x stop · q quit",
    }
}

fn draw_status(f: &mut Frame, area: Rect, app: &App) {
    let rig = app.rig.as_deref().unwrap_or("rig: opening…");
    let rig = match super::pacing::label(app) {
        Some(pace) => format!("{pace} · {rig}"),
        None => rig.to_string(),
    };
    let (text, style) = match &app.status {
        Some(Status::Error(e)) => (
            format!(" ERROR {e}"),
            Style::default().add_modifier(Modifier::REVERSED | Modifier::BOLD),
        ),
        Some(Status::Notice(n)) => (format!(" {n}"), Style::default()),
        None => (" ready".to_string(), Style::default()),
    };
    let rig_w = (rig.chars().count() as u16 + 2).min(area.width / 2);
    let [left, right] =
        Layout::horizontal([Constraint::Min(10), Constraint::Length(rig_w)]).areas(area);
    f.render_widget(Paragraph::new(Span::styled(text, style)), left);
    f.render_widget(
        Paragraph::new(Span::styled(
            format!("{rig} "),
            Style::default().add_modifier(Modifier::DIM),
        ))
        .alignment(ratatui::layout::Alignment::Right),
        right,
    );
}
