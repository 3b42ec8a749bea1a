//! Gains: Kx … Krz, d_ref and the grasp threshold, edited in place; refusals with their reason.

use crate::profile::Gain;
use crate::tui::app::{App, InputTarget, nudge_step};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, Wrap};

fn meaning(g: Gain) -> &'static str {
    match g {
        Gain::Kx => "Eq.1 mm of x per ° of t21+t22",
        Gain::Ky => "Eq.2 mm of y per ° of t11+t12",
        Gain::Kz => "Eq.3 mm of z per mm of d1+d2-dref",
        Gain::Krx => "Eq.4 ° about x per mm of d1-d2",
        Gain::Krz => "Eq.5 ° about z per ° of t21-t22",
        Gain::DRef => "target d1+d2, mm",
        Gain::GraspThreshold => "Eq.6 l2 above this = grasped",
    }
}

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let [table_area, info] =
        Layout::vertical([Constraint::Length(11), Constraint::Min(3)]).areas(area);
    let editing = match &app.input {
        Some(i) => match i.target {
            InputTarget::Gain(g) => Some((g, i.buffer.clone())),
            _ => None,
        },
        None => None,
    };
    let rows = Gain::ALL.iter().enumerate().map(|(i, g)| {
        let sel = i == app.gains.selected;
        let value = match &editing {
            Some((eg, buf)) if eg == g => format!("{buf}_"),
            _ => format!("{}", app.profile.gain(*g)),
        };
        let row = Row::new([
            Cell::from(if sel { "▶" } else { " " }),
            Cell::from(g.key()),
            Cell::from(value),
            Cell::from(format!("±{}", nudge_step(*g))),
            Cell::from(meaning(*g)),
        ]);
        if sel {
            row.style(Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED))
        } else {
            row
        }
    });
    let table = Table::new(
        rows,
        [
            Constraint::Length(1),
            Constraint::Length(19),
            Constraint::Length(10),
            Constraint::Length(7),
            Constraint::Min(10),
        ],
    )
    .header(
        Row::new(["", "key", "value", "step", "meaning (per 5 ms cycle)"])
            .style(Style::default().add_modifier(Modifier::BOLD)),
    )
    .block(
        Block::bordered()
            .title(" Gains (validated on entry; the rig worker reads them at every task) "),
    );
    f.render_widget(table, table_area);

    let mut lines = vec![Line::from(format!(
        " profile {}{}",
        app.profile.source.display(),
        if app.gains.unsaved {
            "  (unsaved changes: s saves)"
        } else {
            ""
        }
    ))];
    if app.campaign.active() {
        lines.push(Line::from(
            " a running campaign keeps the gains its record holds (so it replays exactly);",
        ));
        lines.push(Line::from(
            " edits apply to the next campaign, pick (t on Live) and capture",
        ));
    } else {
        lines.push(Line::from(
            " edits apply from the next pick (t on Live), capture or campaign",
        ));
    }
    if let Some(r) = &app.gains.refusal {
        lines.push(Line::from(format!(" REFUSED: {r}")));
    } else if let Some(p) = &app.gains.saved_to {
        lines.push(Line::from(format!(
            " saved to {} (ffpick check accepts it)",
            p.display()
        )));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(" Profile ")),
        info,
    );
}
