//! The `?` overlay: every key, from the keymap's own table; it scrolls when the terminal is
//! shorter than the table, and its title says which rows are shown.

use crate::tui::app::App;
use crate::tui::keymap::HELP;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::widgets::{Block, Cell, Clear, Row, Table};

pub fn draw(f: &mut Frame, screen: Rect, app: &App) {
    let col = |i: usize| {
        HELP.iter()
            .map(|r| [r.0, r.1, r.2][i].chars().count())
            .max()
            .unwrap_or(0) as u16
    };
    let (at_w, keys_w, what_w) = (col(0).max(4), col(1).max(4), col(2));
    let w = (at_w + keys_w + what_w + 4).min(screen.width);
    let h = (HELP.len() as u16 + 3).min(screen.height);
    // Rows that fit under the border and the header.
    let visible = h.saturating_sub(3) as usize;
    let first = app.help_scroll.min(HELP.len().saturating_sub(visible));
    let last = (first + visible).min(HELP.len());
    let area = screen.centered(Constraint::Length(w), Constraint::Length(h));
    let rows = HELP[first..last]
        .iter()
        .map(|(at, keys, what)| Row::new([Cell::from(*at), Cell::from(*keys), Cell::from(*what)]));
    let title = if visible < HELP.len() {
        format!(
            " Keys {}–{} of {} (↑↓ PgDn scroll · Esc closes) ",
            first + 1,
            last,
            HELP.len()
        )
    } else {
        " Keys (? or Esc closes) ".to_string()
    };
    f.render_widget(Clear, area);
    f.render_widget(
        Table::new(
            rows,
            [
                Constraint::Length(at_w),
                Constraint::Length(keys_w),
                Constraint::Min(10),
            ],
        )
        .header(Row::new(["pane", "keys", "does"]))
        .block(Block::bordered().title(title)),
        area,
    );
}
