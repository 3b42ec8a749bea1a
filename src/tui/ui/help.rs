//! The `?` overlay: every key, from the keymap's own table.

use crate::tui::keymap::HELP;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::widgets::{Block, Cell, Clear, Row, Table};

pub fn draw(f: &mut Frame, screen: Rect) {
    let h = (HELP.len() as u16 + 3).min(screen.height);
    let w = 76.min(screen.width);
    let area = screen.centered(Constraint::Length(w), Constraint::Length(h));
    let rows = HELP
        .iter()
        .map(|(at, keys, what)| Row::new([Cell::from(*at), Cell::from(*keys), Cell::from(*what)]));
    f.render_widget(Clear, area);
    f.render_widget(
        Table::new(
            rows,
            [
                Constraint::Length(9),
                Constraint::Length(18),
                Constraint::Min(20),
            ],
        )
        .header(Row::new(["pane", "keys", "does"]))
        .block(Block::bordered().title(" Keys (? or Esc closes) ")),
        area,
    );
}
