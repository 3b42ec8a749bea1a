//! Campaign: N and condition, start/pause/stop, progress with ETA, the live Table II row, the
//! attempts by outcome with the hold rate, the in-pipeline confusion matrix and the per-task log.

use super::widgets::{confusion_lines, duration, outcome_style, pct};
use crate::campaign::Summary;
use crate::pipeline::AttemptOutcome;
use crate::tui::app::App;
use crate::tui::state::CampaignPhase;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Gauge, Paragraph, Row, Table};

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let [settings, progress, table, outcomes, bottom] = Layout::vertical([
        Constraint::Length(5),
        Constraint::Length(3),
        Constraint::Length(4),
        Constraint::Length(4),
        Constraint::Min(5),
    ])
    .areas(area);
    let c = &app.campaign;
    let state = match &c.phase {
        CampaignPhase::Idle => "IDLE (s starts)".to_string(),
        CampaignPhase::Starting => "STARTING…".to_string(),
        CampaignPhase::Running => "RUNNING (p pauses, x stops)".to_string(),
        CampaignPhase::Paused => "PAUSED (p resumes)".to_string(),
        CampaignPhase::Stopping => "STOPPING after the task in flight…".to_string(),
        CampaignPhase::Finished { stopped: true } => "STOPPED".to_string(),
        CampaignPhase::Finished { stopped: false } => "FINISHED".to_string(),
    };
    let cond = if c.estimation {
        "5-DoF + estimation"
    } else {
        "5-DoF only"
    };
    let next = match c.resuming() {
        Some(r) => format!(
            "resume {} ({}/{} done, seed {})",
            r.dir.display(),
            r.done,
            r.trials,
            r.seed
        ),
        None => format!(
            "new, seed {}{}",
            c.seed,
            match c.incomplete.len() {
                0 => String::new(),
                n => format!(" ({n} incomplete: c resumes)"),
            }
        ),
    };
    let lines = vec![
        Line::from(format!(
            " tasks {}   condition {cond}   state {state}",
            c.trials
        )),
        Line::from(format!(" next   {next}")),
        Line::from(format!(
            " record {}",
            c.dir
                .as_ref()
                .map_or("-".to_string(), |d| d.display().to_string())
        )),
    ];
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" Campaign (paper Table II) ")),
        settings,
    );

    let s = c.tally.summary();
    let done = s.trials;
    let total = u64::from(c.total.max(1));
    let ratio = (done as f64 / total as f64).clamp(0.0, 1.0);
    let eta = c.eta().map_or(String::new(), |(s, lower)| {
        format!("  ETA {}{}", if lower { "≥ " } else { "" }, duration(s))
    });
    f.render_widget(
        Gauge::default()
            .block(Block::bordered().title(" Progress "))
            .ratio(ratio)
            .use_unicode(true)
            .label(format!(
                "{done}/{} tasks ({:.0} %){eta}",
                c.total,
                ratio * 100.0
            )),
        progress,
    );

    let bold = Style::default().add_modifier(Modifier::BOLD);
    let any = s.trials > 0;
    let row = Row::new([
        Cell::from(cond),
        Cell::from(if any {
            format!("{:.1}", s.mean_task_time_s)
        } else {
            "-".into()
        }),
        Cell::from(pct(s.success_rate)),
        Cell::from(format!(
            "{}/{}/{}",
            s.placed.one, s.placed.zero, s.placed.multiple
        )),
        Cell::from(pct(s.estimation_accuracy)),
        Cell::from(if any {
            format!("{:.0}", s.picks_per_hour)
        } else {
            "-".into()
        }),
    ]);
    f.render_widget(
        Table::new(
            [row],
            [
                Constraint::Length(19),
                Constraint::Length(8),
                Constraint::Length(8),
                Constraint::Length(9),
                Constraint::Length(8),
                Constraint::Min(7),
            ],
        )
        .header(
            Row::new([
                "condition",
                "time s",
                "success",
                "1/0/≥2",
                "est.acc",
                "picks/h",
            ])
            .style(bold),
        )
        .block(Block::bordered().title(table_title(&s))),
        table,
    );
    draw_outcomes(f, outcomes, &s);

    let [matrix, log] =
        Layout::horizontal([Constraint::Length(36), Constraint::Min(20)]).areas(bottom);
    f.render_widget(
        Paragraph::new(confusion_lines(&s.confusion.0))
            .block(Block::bordered().title(" In-pipeline estimates ")),
        matrix,
    );
    let room = log.height.saturating_sub(2) as usize;
    let start = c.log.len().saturating_sub(room);
    let lines: Vec<Line> = c
        .log
        .iter()
        .skip(start)
        .map(|l| Line::from(l.clone()))
        .collect();
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" Tasks ")),
        log,
    );
}

/// Every outcome class as "letter name count", packed into lines of the block's width without
/// splitting a class; the title carries the hold rate.
fn draw_outcomes(f: &mut Frame, area: Rect, s: &Summary) {
    let o = &s.outcomes;
    let title = if o.total() > 0 {
        format!(
            " Attempts by outcome · held after the lift {} ({} of {} with contact) ",
            pct(s.hold_rate),
            o.get(AttemptOutcome::Held),
            o.with_contact()
        )
    } else {
        " Attempts by outcome ".to_string()
    };
    let room = area.width.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = Vec::new();
    let mut line: Vec<Span> = Vec::new();
    let mut used = 0;
    for c in AttemptOutcome::ALL {
        let rest = format!(" {} {}", c.name(), o.get(c));
        let w = 1 + 1 + rest.chars().count();
        if used > 0 && used + 2 + w > room {
            lines.push(Line::from(std::mem::take(&mut line)));
            used = 0;
        }
        if used > 0 {
            line.push(Span::raw("  "));
            used += 2;
        }
        line.push(Span::raw(" "));
        line.push(Span::styled(c.letter().to_string(), outcome_style(c)));
        line.push(Span::raw(rest));
        used += w;
    }
    lines.push(Line::from(line));
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(title)),
        area,
    );
}

/// The Table II row's title; a real rig's says how many tasks the technician counted.
fn table_title(s: &crate::campaign::Summary) -> String {
    if s.verified + s.unverified == 0 {
        return " Table II row (mean task time in rig seconds) ".into();
    }
    format!(
        " Table II row (rig seconds) · {} counted, {} unverified ",
        s.verified, s.unverified
    )
}
