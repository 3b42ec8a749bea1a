//! Gains: every tunable number of the profile (the paper's gains first, then `[control]`,
//! `[grasp]`, the estimator's C and gamma), grouped by section, with unit, step, the range
//! `validate()` holds it to and what it means; refusals with their reason.

use crate::profile::Gain;
use crate::profile::tunables::doc_of;
use crate::tui::app::{App, InputTarget};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, TableState, Wrap};

/// The paper's words for its gains (per 5 ms cycle).
fn meaning(key: &str) -> Option<&'static str> {
    let g = Gain::ALL.into_iter().find(|g| g.key() == key)?;
    Some(match g {
        Gain::Kx => "Eq.1 mm of x per ° of t21+t22",
        Gain::Ky => "Eq.2 mm of y per ° of t11+t12",
        Gain::Kz => "Eq.3 mm of z per mm of d1+d2-dref",
        Gain::Krx => "Eq.4 ° about x per mm of d1-d2",
        Gain::Krz => "Eq.5 ° about z per ° of t21-t22",
        Gain::DRef => "target d1+d2, mm",
        Gain::GraspThreshold => "Eq.6 l2 above this = grasped",
    })
}

/// A number in at most 10 characters.
fn short(v: f64) -> String {
    let s = format!("{v}");
    if s.len() <= 10 { s } else { format!("{v:.3e}") }
}

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let [table_area, info] =
        Layout::vertical([Constraint::Min(6), Constraint::Length(5)]).areas(area);
    let g = &app.gains;
    let editing = match &app.input {
        Some(i) => match &i.target {
            InputTarget::Key(k) => Some((k.clone(), i.buffer.clone())),
            _ => None,
        },
        None => None,
    };
    let mut rows = Vec::new();
    let mut selected_row = 0;
    let mut group = "";
    for (i, t) in g.keys.iter().enumerate() {
        if t.group != group {
            group = t.group;
            rows.push(
                Row::new([Cell::from(""), Cell::from(format!("[{group}]"))])
                    .style(Style::default().add_modifier(Modifier::BOLD)),
            );
        }
        let sel = i == g.selected;
        if sel {
            selected_row = rows.len();
        }
        let value = match &editing {
            Some((k, buf)) if *k == t.key => format!("{buf}_"),
            _ => app.profile.number(&t.key).map_or("-".into(), short),
        };
        let name = t.key.split_once('.').map_or(t.key.as_str(), |(_, n)| n);
        let what = meaning(&t.key)
            .map(str::to_string)
            .or_else(|| doc_of(&t.key))
            .unwrap_or_default();
        let row = Row::new([
            Cell::from(if sel { "▶" } else { " " }),
            Cell::from(name.to_string()),
            Cell::from(value),
            Cell::from(t.unit),
            Cell::from(format!("±{}", short(app.step_of(i)))),
            Cell::from(
                g.rules
                    .get(i)
                    .cloned()
                    .flatten()
                    .unwrap_or_else(|| "any".into()),
            ),
            Cell::from(what),
        ]);
        rows.push(if sel {
            row.style(Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED))
        } else {
            row
        });
    }
    let name_w = g
        .keys
        .iter()
        .map(|t| t.key.split_once('.').map_or(0, |(_, n)| n.chars().count()))
        .chain([18])
        .max()
        .unwrap_or(18) as u16;
    let rule_w = g
        .rules
        .iter()
        .flatten()
        .map(|r| r.chars().count())
        .max()
        .unwrap_or(5)
        .clamp(5, 18) as u16;
    let table = Table::new(
        rows,
        [
            Constraint::Length(1),
            Constraint::Length(name_w),
            Constraint::Length(10),
            Constraint::Length(6),
            Constraint::Length(7),
            Constraint::Length(rule_w),
            Constraint::Min(10),
        ],
    )
    .header(
        Row::new(["", "key", "value", "unit", "step", "valid", "meaning"])
            .style(Style::default().add_modifier(Modifier::BOLD)),
    )
    .block(Block::bordered().title(format!(
        " Gains {}/{} (validated on entry; far from the start value asks first) ",
        g.selected + 1,
        g.keys.len()
    )));
    let mut state = TableState::default().with_selected(Some(selected_row));
    f.render_stateful_widget(table, table_area, &mut state);
    draw_info(f, info, app);
}

fn draw_info(f: &mut Frame, area: Rect, app: &App) {
    let mut lines = vec![Line::from(format!(
        " profile {}{}",
        app.profile.source.display(),
        if app.gains.unsaved {
            "  (unsaved changes: s saves)"
        } else {
            ""
        }
    ))];
    lines.push(Line::from(if app.campaign.active() {
        " a running campaign keeps the gains its record holds; edits apply to the next one"
    } else {
        " edits apply from the next pick (t on Live), capture or campaign"
    }));
    if let Some(r) = &app.gains.refusal {
        lines.push(Line::from(format!(" REFUSED: {r}")));
    } else if let Some(p) = &app.gains.saved_to {
        lines.push(Line::from(format!(
            " saved to {} (comments kept; ffpick check accepts it)",
            p.display()
        )));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(" Profile ")),
        area,
    );
}
