//! The Messages view: every status message of the session, whole (wrapped), newest first, with
//! its time and level.

use crate::tui::app::App;
use crate::tui::messages::Level;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

/// `skip`: the newest messages scrolled past.
pub fn draw(f: &mut Frame, screen: Rect, app: &App, skip: usize) {
    // The whole width between the tab bar and the status line.
    let area = Rect {
        y: screen.y + 1,
        height: screen.height.saturating_sub(2),
        ..screen
    };
    let n = app.messages.len();
    let lines: Vec<Line> = app
        .messages
        .newest_first()
        .skip(skip)
        .map(|m| {
            let style = match m.level {
                Level::Error => Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED),
                Level::Info => Style::default().add_modifier(Modifier::DIM),
            };
            Line::from(vec![
                Span::raw(format!("{} ", m.at)),
                Span::styled(format!("{:<5}", m.level.label()), style),
                Span::raw(format!(" {}", m.text)),
            ])
        })
        .collect();
    let title = if n == 0 {
        " Messages: none yet (Esc closes) ".to_string()
    } else {
        format!(
            " Messages {}–{n} of {n}, newest first (↑↓ PgDn scroll · Esc closes) ",
            (skip + 1).min(n)
        )
    };
    f.render_widget(Clear, area);
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(title)),
        area,
    );
}
