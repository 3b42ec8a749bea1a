//! The Cell overlay (`a`): hand pose, jog step, teach points and the taught profile's diff.

use crate::app::teach::Step;
use crate::tui::app::App;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

pub fn draw(f: &mut Frame, screen: Rect, app: &App) {
    let c = &app.cell;
    let mut lines = vec![
        Line::from(match app.live.pose {
            Some(p) => format!("hand {p}"),
            None => "hand: no pose yet".into(),
        }),
        Line::from(format!(
            "jog step {} mm / {}° (s) · arrows x y · PgUp PgDn z · [ ] rz",
            c.step_mm(),
            c.step_deg()
        )),
        Line::from("o open · c close · H home · R retract · h HALT NOW"),
    ];
    if let Some(cb) = &app.profile.rig().cobotta {
        lines.push(Line::from(format!(
            "ext speed {:.0} % (+ -)",
            cb.ext_speed_pct[0]
        )));
    }
    lines.push(Line::from("teach (n next, Enter records):"));
    for (i, s) in Step::ALL.iter().enumerate() {
        let mark = if i == c.point % Step::ALL.len() {
            '>'
        } else {
            ' '
        };
        let at = c.points.get(*s).map_or("-".to_string(), |p| {
            format!("({:.1}, {:.1}, {:.1})", p.x, p.y, p.z)
        });
        lines.push(Line::from(format!("{mark} {:<15} {at}", s.name())));
    }
    lines.push(Line::from(format!("  {}", c.point().prompt())));
    match &c.proposal {
        Some((_, diff)) => {
            lines.push(Line::from("taught profile (w writes):"));
            lines.extend(diff.lines().map(|l| Line::from(l.to_string())));
        }
        None => lines.push(Line::from("w: show the taught profile's diff")),
    }
    let h = (lines.len() as u16 + 2).min(screen.height);
    let w = 100.min(screen.width);
    let area = screen.centered(Constraint::Length(w), Constraint::Length(h));
    f.render_widget(Clear, area);
    let title = if c.busy {
        " Cell (moving…) — a closes "
    } else {
        " Cell — a closes "
    };
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(title)),
        area,
    );
}
