//! Top view of both bins (Canvas), base y to the right and base x down: the rims (labelled),
//! the last attempts' start points, each as its outcome letter (coloured as well), and the hand
//! as a `+` drawn last so that it is always visible; axis labels and a scale under the map, a
//! legend beside it when there is room.

use super::widgets::outcome_style;
use crate::pipeline::AttemptOutcome;
use crate::tui::app::App;
use crate::tui::binmap::{RECENT_ATTEMPTS, bounds, columns_for, outline, view};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::widgets::canvas::{Canvas, Line as Seg};
use ratatui::widgets::{Block, Borders};

/// "T feedback timeout" and a space.
const LEGEND_W: u16 = 19;
/// The legend only shows beside a canvas at least this wide.
const MIN_CANVAS_W: u16 = 16;

fn bins(app: &App) -> [&crate::profile::BinSection; 2] {
    [&app.profile.rig().bin, &app.profile.rig().output_bin]
}

/// Columns the map wants in an area `height` rows tall (borders and the legend included), at
/// most `room`. A narrower canvas still draws the bins undistorted, only smaller.
pub fn width(app: &App, height: u16, room: u16) -> u16 {
    let canvas = columns_for(&bins(app), height.saturating_sub(2));
    (canvas + LEGEND_W + 2).min(room)
}

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let map = &app.live.map;
    let inner = Block::bordered().inner(area);
    let legend = inner.width >= MIN_CANVAS_W + LEGEND_W;
    let [canvas_area, legend_area] = Layout::horizontal([
        Constraint::Min(4),
        Constraint::Length(if legend { LEGEND_W } else { 0 }),
    ])
    .areas(inner);
    let both = bins(app);
    let (xb, yb) = bounds(&both, canvas_area.width, canvas_area.height);
    let per_col = (xb[1] - xb[0]) / f64::from(canvas_area.width.max(1));
    // Axes and scale on the bottom border: base y runs right, base x down.
    let block = Block::bordered()
        .title(format!(
            " Bins from above, last {} (z clears) ",
            map.recent.len().min(RECENT_ATTEMPTS)
        ))
        .title_bottom(format!(
            " →y {:.0}…{:.0} ↓x {:.0}…{:.0} mm, {per_col:.0} mm/col ",
            xb[0], xb[1], -yb[1], -yb[0]
        ));
    f.render_widget(block, area);
    let rims = both.map(outline);
    let hand = app.live.pose;
    let jaw = app.profile.grasp().open_width_mm / 2.0;
    let canvas = Canvas::default()
        .block(Block::new().borders(Borders::NONE))
        .marker(Marker::Braille)
        .x_bounds(xb)
        .y_bounds(yb)
        .paint(move |ctx| {
            for (rim, name) in rims.iter().zip(["pick", "out"]) {
                for i in 0..4 {
                    let (a, b) = (view(rim[i]), view(rim[(i + 1) % 4]));
                    ctx.draw(&Seg::new(a.0, a.1, b.0, b.1, Color::Gray));
                }
                // The name inside the rim's first corner seen on screen (top left).
                let (lx, ly) = rim
                    .iter()
                    .map(|c| view(*c))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), c| {
                        (x.min(c.0), y.max(c.1))
                    });
                ctx.print(lx, ly, Span::styled(name, Style::default().fg(Color::Gray)));
            }
            ctx.layer();
            for m in &map.recent {
                let (x, y) = view((m.xy[0], m.xy[1]));
                ctx.print(
                    x,
                    y,
                    Span::styled(m.outcome.letter().to_string(), outcome_style(m.outcome)),
                );
            }
            if let Some(p) = hand {
                // The jaws close along the hand's y: the line spans the opening.
                let (s, c) = p.rz.to_radians().sin_cos();
                let (a, b) = (
                    view((p.x + s * jaw, p.y - c * jaw)),
                    view((p.x - s * jaw, p.y + c * jaw)),
                );
                ctx.draw(&Seg::new(a.0, a.1, b.0, b.1, Color::White));
                ctx.layer();
                let (x, y) = view((p.x, p.y));
                ctx.print(
                    x,
                    y,
                    Span::styled(
                        "+",
                        Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED),
                    ),
                );
            }
        });
    f.render_widget(canvas, canvas_area);
    if legend {
        let mut lines = vec![Line::from(vec![
            Span::styled(
                " +",
                Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED),
            ),
            Span::raw(" hand, ─ jaws"),
        ])];
        lines.extend(AttemptOutcome::ALL.iter().rev().map(|&o| {
            Line::from(vec![
                Span::raw(" "),
                Span::styled(o.letter().to_string(), outcome_style(o)),
                Span::styled(format!(" {}", o.name()), Style::default()),
            ])
        }));
        f.render_widget(Paragraph::new(lines), legend_area);
    }
}
