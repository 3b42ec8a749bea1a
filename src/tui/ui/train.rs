//! Train: the model in use (hash, when and from what it was trained, test, CV and held-out
//! picked accuracy, from its training note); one key retrains in the background.

use super::widgets::confusion_lines;
use crate::tui::app::App;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};

pub fn draw(f: &mut Frame, area: Rect, app: &App) {
    let [summary, matrix] =
        Layout::vertical([Constraint::Length(9), Constraint::Min(6)]).areas(area);
    let t = &app.train;
    let e = app.profile.estimator();
    let state = match (&t.loaded, &t.result) {
        _ if t.busy => "TRAINING… (the UI keeps running; the model below stays in use)".into(),
        (Some(_), Some(_)) if t.runs > 0 => "model trained in this session, in use".into(),
        (Some(_), Some(_)) => "model loaded from its file, in use (t retrains)".into(),
        (Some(h), None) => format!("model {h} in use; it has no training note (t retrains)"),
        (None, _) => "no model yet: t trains one".into(),
    };
    let (have, _) = app.capture.progress();
    let mut lines = vec![
        Line::from(format!(" state    {state}")),
        Line::from(format!(
            " dataset  {} ({} samples, {} in the plan)",
            e.dataset,
            app.capture.dataset.as_ref().map_or(0, |d| d.total),
            have
        )),
        Line::from(format!(
            " features {} band {:.0}–{:.0} Hz, {:?} window",
            e.channels.join("+"),
            e.band_hz[0],
            e.band_hz[1],
            e.window
        )),
    ];
    match &t.result {
        Some(r) => {
            lines.push(Line::from(format!(
                " model    {} (hash {})",
                r.model_path, r.model_hash
            )));
            lines.push(Line::from(format!(
                " trained  {} from {} ({} samples), C {} gamma {}",
                r.trained_at, r.dataset, r.samples, r.c, r.gamma
            )));
            lines.push(Line::from(format!(
                " accuracy test {:.1} %  {}-fold CV {:.1} %  held-out picked {}",
                r.test_accuracy * 100.0,
                e.cv_folds,
                r.cv_accuracy * 100.0,
                r.picked_accuracy
                    .map_or("- (none held out)".to_string(), |a| format!(
                        "{:.1} %",
                        a * 100.0
                    ))
            )));
        }
        None => lines.push(Line::from(format!(
            " svm      C {}  gamma {} (from the profile)",
            e.c, e.gamma
        ))),
    }
    if let Some(err) = &t.error {
        lines.push(Line::from(format!(" FAILED: {err}")));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(" Training ")),
        summary,
    );
    let body = match &t.result {
        Some(r) => confusion_lines(&r.confusion),
        None => vec![Line::from(" (after training)")],
    };
    f.render_widget(
        Paragraph::new(body).block(
            Block::bordered()
                .title(" Test-set confusion, bolts held (paper Fig. 14); [ ] = correct "),
        ),
        matrix,
    );
}
