//! Live: six TK-01 gauges with saturation, the Eq. 6 l2 norm against the threshold, pipeline
//! state and hand pose, loop health, a scrolling chart of one channel and the top view of the bin.

use super::widgets::bar;
use crate::grasp::l2_norm;
use crate::sensor::{CHANNELS, Sample};
use crate::tui::app::App;
use crate::tui::apply::live_l2;
use crate::tui::state::CHART_CHANNELS;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};

/// Gauge order on screen, one line each: finger 1's two tilts and its depression, then finger 2's.
const GAUGES: [&str; 6] = ["t11", "t12", "d1", "t21", "t22", "d2"];

/// A real link's health takes four lines (the simulation's two).
fn health_rows(app: &App) -> u16 {
    let h = &app.live.health;
    let real = h.frames_ok + h.frames_malformed + h.frames_out_of_range + h.frames_dropped > 0;
    if real && app.rig.as_deref() != Some("no rig") {
        6
    } else {
        4
    }
}

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let health_h = health_rows(app);
    let [top, bottom] =
        Layout::vertical([Constraint::Length(6 + health_h), Constraint::Min(5)]).areas(area);
    // The chart keeps at least half the row.
    let map_w = super::binmap::width(app, bottom.height, bottom.width / 2);
    let [chart, map] =
        Layout::horizontal([Constraint::Min(10), Constraint::Length(map_w)]).areas(bottom);
    let [gauges, side] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(top);
    let [pipe, health] =
        Layout::vertical([Constraint::Length(6), Constraint::Length(health_h)]).areas(side);
    draw_gauges(f, gauges, app);
    draw_pipeline(f, pipe, app);
    draw_health(f, health, app);
    draw_chart(f, chart, app);
    super::binmap::draw(f, map, app);
}

fn draw_gauges(f: &mut Frame, area: Rect, app: &App) {
    let s = app.profile.sensor();
    let block = Block::bordered().title(format!(
        " Sensors  tilt ±{:.1}°  d {:.2}–{:.2} mm ",
        s.tilt_range_deg, s.depression_min_mm, s.depression_max_mm
    ));
    let inner_w = area.width.saturating_sub(2) as usize;
    // name 4, value 8, space, bar, flag 5
    let bar_w = inner_w.saturating_sub(4 + 8 + 1 + 5).max(4);
    let mut lines = Vec::new();
    let Some(sample) = app.live.last.as_ref() else {
        lines.push(Line::from(" waiting for the first sample…"));
        f.render_widget(Paragraph::new(lines).block(block), area);
        return;
    };
    let values = sample.channels();
    for name in GAUGES {
        let i = CHANNELS.iter().position(|c| *c == name).unwrap_or(0);
        // No "-0.0" on screen.
        let v = if values[i] == 0.0 { 0.0 } else { values[i] };
        let is_d = name.starts_with('d');
        let (val, b) = if is_d {
            (
                format!("{v:5.2}mm"),
                bar(
                    v,
                    s.depression_min_mm,
                    s.depression_max_mm,
                    bar_w,
                    None,
                    None,
                ),
            )
        } else {
            (
                format!("{v:+5.1}° "),
                bar(
                    v,
                    -s.tilt_range_deg,
                    s.tilt_range_deg,
                    bar_w,
                    Some(0.0),
                    None,
                ),
            )
        };
        let sat = sample.is_saturated(i);
        let flag = if sat { " SAT " } else { "     " };
        let style = if sat {
            Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED)
        } else {
            Style::default()
        };
        lines.push(Line::from(vec![
            Span::raw(format!("{name:<4}{val:>8} ")),
            Span::raw(b),
            Span::styled(flag, style),
        ]));
    }
    if let Some((l2, over)) = live_l2(app) {
        let thr = app.profile.grasp().l2_threshold;
        let hi = (thr * 2.0).max(l2);
        let flag = if over { " OVER" } else { " ok  " };
        lines.push(Line::from(vec![
            Span::styled(
                format!("l2  {l2:6.2}   "),
                Style::default().add_modifier(Modifier::BOLD),
            ),
            Span::raw(bar(l2, 0.0, hi, bar_w, None, Some(thr))),
            Span::styled(
                flag,
                if over {
                    Style::default().add_modifier(Modifier::BOLD | Modifier::REVERSED)
                } else {
                    Style::default()
                },
            ),
        ]));
        lines.push(Line::from(format!(
            "    Eq.6 threshold ┃ {thr:.2}: {}",
            if over { "GRASPED" } else { "not grasped" }
        )));
    }
    f.render_widget(Paragraph::new(lines).block(block), area);
}

fn draw_pipeline(f: &mut Frame, area: Rect, app: &App) {
    let phase = if app.live.phase.is_empty() {
        "-"
    } else {
        &app.live.phase
    };
    let pose = match app.live.pose {
        Some(p) => vec![
            Line::from(format!(" hand x{:7.1} y{:7.1} z{:6.1} mm", p.x, p.y, p.z)),
            Line::from(format!(
                "      rx{:6.1} ry{:6.1} rz{:6.1} °",
                p.rx, p.ry, p.rz
            )),
        ],
        None => vec![Line::from(" hand  -")],
    };
    let mut lines = vec![Line::from(vec![
        Span::raw(" state "),
        Span::styled(
            phase.to_string(),
            Style::default().add_modifier(Modifier::BOLD),
        ),
    ])];
    lines.extend(pose);
    lines.push(Line::from(match (&app.live.last_try, app.live.trying) {
        (_, true) => " pick  RUNNING…".to_string(),
        (Some(t), false) => format!(" pick  {t}"),
        (None, false) => " pick  - (t tries one)".to_string(),
    }));
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" Pipeline ")),
        area,
    );
}

/// Loop health in words: what the figures count and against which limit, for the rig this
/// session really has (a rig that failed to open is said so, never shown as a simulated link).
fn draw_health(f: &mut Frame, area: Rect, app: &App) {
    let h = &app.live.health;
    let bad = h.frames_malformed + h.frames_out_of_range + h.frames_dropped;
    let period_ms = app.profile.sensor().period_ms;
    let no_rig = app.rig.as_deref() == Some("no rig");
    let (title, lines) = if no_rig {
        (
            " Loop health: no rig ",
            vec![
                Line::from(" the rig did not open: m shows why"),
                Line::from(" nothing is measured"),
            ],
        )
    } else if h.frames_ok == 0 && bad == 0 {
        (
            " Loop health: simulated ",
            vec![
                Line::from(format!(
                    " {} samples from the simulation",
                    app.live.received
                )),
                Line::from(" no serial frames to count"),
            ],
        )
    } else {
        (
            " Loop health: TK-01 link ",
            vec![
                Line::from(format!(
                    " {:.1} Hz, want {:.0}",
                    h.rate_hz,
                    1000.0 / period_ms
                )),
                Line::from(format!(
                    " gaps p99 {:.2} ms; {} late >{:.1} ms",
                    h.jitter_p99_ms,
                    h.missed_cycles,
                    1.5 * period_ms
                )),
                Line::from(format!(
                    " frames {} ok · {} bad",
                    h.frames_ok, h.frames_malformed
                )),
                Line::from(format!(
                    " {} out of range · {} lost{}",
                    h.frames_out_of_range,
                    h.frames_dropped,
                    if bad > 0 { " ⚠" } else { "" }
                )),
            ],
        )
    };
    f.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(Block::bordered().title(title)),
        area,
    );
}

fn channel_value(s: &Sample, ch: usize) -> f64 {
    if ch < 6 { s.channels()[ch] } else { l2_norm(s) }
}

fn draw_chart(f: &mut Frame, area: Rect, app: &App) {
    let ch = app.live.channel.min(CHART_CHANNELS.len() - 1);
    let name = CHART_CHANNELS[ch];
    let s = app.profile.sensor();
    let hist = &app.live.history;
    let t_end = hist.back().map_or(0.0, |x| x.t);
    let window = 3.0;
    let data: Vec<(f64, f64)> = hist
        .iter()
        .map(|x| (x.t - t_end, channel_value(x, ch)))
        .collect();
    let thr = app.profile.grasp().l2_threshold;
    let (lo, hi, unit) = match name {
        "l2" => (0.0, data.iter().map(|p| p.1).fold(thr * 2.0, f64::max), ""),
        n if n.starts_with('d') => (s.depression_min_mm, s.depression_max_mm, " mm"),
        _ => (-s.tilt_range_deg, s.tilt_range_deg, "°"),
    };
    let thr_line: Vec<(f64, f64)> = (0..=60)
        .map(|i| (-window + i as f64 * window / 60.0, thr))
        .collect();
    let mut sets = vec![
        Dataset::default()
            .name(name)
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .data(&data),
    ];
    if name == "l2" {
        sets.push(
            Dataset::default()
                .name("threshold ·")
                .marker(Marker::Dot)
                .graph_type(GraphType::Scatter)
                .data(&thr_line),
        );
    }
    let title = format!(" {name}{unit}, last {window:.0} s of rig time ");
    let chart = Chart::new(sets)
        .block(Block::bordered().title(title))
        .x_axis(
            Axis::default()
                .bounds([-window, 0.0])
                .labels([format!("-{window:.0} s"), "now".to_string()]),
        )
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([format!("{lo:.1}"), format!("{hi:.1}")]),
        );
    f.render_widget(chart, area);
}
