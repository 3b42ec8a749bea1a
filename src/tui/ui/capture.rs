//! Capture: the paper's dataset plan as a checklist, the last trace and its spectrum with the
//! feature band marked.

use crate::sensor::CHANNELS;
use crate::tui::app::App;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::{Axis, Block, Chart, Dataset, Gauge, GraphType, Paragraph};

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let lines = plan_lines(app);
    // As wide as its longest line, leaving the charts at least 30 columns.
    let want = lines.iter().map(|l| l.width()).max().unwrap_or(0) as u16 + 2;
    let left_w = want.clamp(40, area.width.saturating_sub(30).max(40));
    let [left, right] =
        Layout::horizontal([Constraint::Length(left_w), Constraint::Min(30)]).areas(area);
    let [list, progress] =
        Layout::vertical([Constraint::Min(6), Constraint::Length(3)]).areas(left);
    f.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(Block::bordered().title(" Plan (paper §IV-B) ")),
        list,
    );
    let (have, want) = app.capture.progress();
    let ratio = if want > 0 {
        have as f64 / want as f64
    } else {
        0.0
    };
    f.render_widget(
        Gauge::default()
            .block(Block::bordered().title(" Plan progress "))
            .ratio(ratio.clamp(0.0, 1.0))
            .use_unicode(true)
            .label(format!("{have}/{want} samples ({:.0} %)", ratio * 100.0)),
        progress,
    );
    let [trace, spectrum] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(right);
    draw_trace(f, trace, app);
    draw_spectrum(f, spectrum, app);
}

/// "2 bolts, pose 3": a class and pose in few words.
fn short(count: u32, pose: Option<crate::rig::GraspPose>) -> String {
    let n = if count == 1 {
        "1 bolt".to_string()
    } else {
        format!("{count} bolts")
    };
    match pose.filter(|_| count > 0) {
        Some(p) => format!("{n}, pose {}", p.number()),
        None => n,
    }
}

/// What Space captures next, in words.
fn next_line(app: &App) -> String {
    let c = &app.capture;
    match (c.choice, c.next_step()) {
        (Some((n, p)), _) => format!(
            " Space: {}{} (b/o change)",
            short(n, p),
            if c.cell_full(n, p) {
                ", beyond the plan"
            } else {
                ""
            }
        ),
        (None, Some((n, p))) => format!(" Space: {} (plan; b/o choose)", short(n, p)),
        (None, None) => " plan complete; b/o choose one beyond it".to_string(),
    }
}

fn plan_lines(app: &App) -> Vec<Line<'static>> {
    let c = &app.capture;
    let mut lines = Vec::new();
    let Some(ds) = &c.dataset else {
        lines.push(Line::from(" loading the dataset…"));
        return lines;
    };
    let next = match c.choice {
        Some((n, p)) => ds
            .rows
            .iter()
            .position(|r| r.count == n && (n != 1 || p.is_none() || r.pose == p)),
        None => ds.rows.iter().position(|r| !r.done()),
    };
    for (i, r) in ds.rows.iter().enumerate() {
        let mark = if r.done() { "[x]" } else { "[ ]" };
        let arrow = if Some(i) == next { "▶" } else { " " };
        let label = r.short_label();
        let line = format!("{arrow}{mark} {label:<26} {:>2}/{:<2}", r.have, r.want);
        lines.push(if Some(i) == next {
            Line::styled(line, Style::default().add_modifier(Modifier::BOLD))
        } else {
            Line::from(line)
        });
    }
    lines.push(Line::from(next_line(app)));
    if app.profile.rig().kind == crate::profile::RigKind::Cobotta {
        lines.push(Line::from(
            " place the bolts between the open fingers, then Space",
        ));
    }
    if let Some(p) = &c.picks {
        lines.push(Line::from(format!(
            " p: {}/{} picked{} · 0: {} · 1: {} · 2+: {}",
            p.added,
            p.of,
            if c.busy { " so far" } else { "" },
            p.classes[0],
            p.classes[1],
            p.classes[2]
        )));
    }
    if let Some(p) = &ds.picked {
        lines.push(Line::from(format!(
            " picked: 0 {} · 1 {} · 2 {} (staged plan {} each)",
            p.picked[0], p.picked[1], p.picked[2], p.per_class
        )));
        lines.push(Line::from(format!(
            " class 2: {} staged 2-bolt samples fill it",
            p.staged_two_needed()
        )));
    }
    lines.push(Line::from(format!(
        " dataset {}: {} samples{}",
        ds.name,
        ds.total,
        if c.busy { "  CAPTURING…" } else { "" }
    )));
    lines
}

fn draw_trace(f: &mut Frame, area: Rect, app: &App) {
    let ch = app.capture.channel.min(5);
    let name = CHANNELS[ch];
    let Some(last) = &app.capture.last else {
        f.render_widget(
            Paragraph::new(" none: no sample yet, or the last one was discarded")
                .block(Block::bordered().title(" Last trace ")),
            area,
        );
        return;
    };
    let tr = &last.trace;
    let t0 = tr.t.first().copied().unwrap_or(0.0);
    let data: Vec<(f64, f64)> =
        tr.t.iter()
            .zip(&tr.rows)
            .map(|(t, r)| (t - t0, r[ch]))
            .collect();
    let len = data.last().map_or(1.0, |p| p.0.max(0.1));
    let (lo, hi) = data
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    let chart = Chart::new(vec![
        Dataset::default()
            .name(name)
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .data(&data),
    ])
    .block(Block::bordered().title(format!(
        " Last trace {name}: {} ",
        last.label.split(" (").next().unwrap_or("")
    )))
    .x_axis(
        Axis::default()
            .bounds([0.0, len])
            .labels(["0 s".to_string(), format!("{len:.1} s")]),
    )
    .y_axis(
        Axis::default()
            .bounds([lo, hi])
            .labels([format!("{lo:.1}"), format!("{hi:.1}")]),
    );
    f.render_widget(chart, area);
}

fn draw_spectrum(f: &mut Frame, area: Rect, app: &App) {
    let ch = app.capture.channel.min(5);
    let band = app.profile.estimator().band_hz;
    let title = format!(
        " Spectrum {}  band {:.0}–{:.0} Hz marked ¦ ",
        CHANNELS[ch], band[0], band[1]
    );
    let Some(spec) = app.capture.spectra.get(ch) else {
        f.render_widget(
            Paragraph::new(" (after the first sample)").block(Block::bordered().title(title)),
            area,
        );
        return;
    };
    let fmax = (band[1] * 2.0).min(spec.last().map_or(50.0, |p| p.0));
    let data: Vec<(f64, f64)> = spec.iter().copied().filter(|p| p.0 <= fmax).collect();
    let amax = data.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-6);
    let edge =
        |x: f64| -> Vec<(f64, f64)> { (0..=20).map(|i| (x, amax * i as f64 / 20.0)).collect() };
    let (lo_edge, hi_edge) = (edge(band[0]), edge(band[1]));
    let chart = Chart::new(vec![
        Dataset::default()
            .name("amplitude")
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .data(&data),
        Dataset::default()
            .name("band ¦")
            .marker(Marker::Dot)
            .graph_type(GraphType::Scatter)
            .data(&lo_edge),
        Dataset::default()
            .marker(Marker::Dot)
            .graph_type(GraphType::Scatter)
            .data(&hi_edge),
    ])
    .block(Block::bordered().title(title))
    .x_axis(
        Axis::default()
            .bounds([0.0, fmax])
            .labels(["0 Hz".to_string(), format!("{fmax:.0} Hz")]),
    )
    .y_axis(
        Axis::default()
            .bounds([0.0, amax])
            .labels(["0".to_string(), format!("{amax:.2}")]),
    );
    f.render_widget(chart, area);
}
