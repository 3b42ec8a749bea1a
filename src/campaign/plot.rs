//! The campaign report as a self-contained SVG (`ffpick report --svg`): the task-time histogram,
//! the in-pipeline confusion matrix (paper Fig. 15), the attempts by outcome class and the
//! d1 + d2 course during the close of a few attempts per class. Written by hand so it opens in
//! any browser with no plotting crate.

use super::{Confusion, Summary, TaskRecord};
use crate::pipeline::AttemptOutcome;
use std::fmt::Write as _;

/// Close courses drawn per outcome class (the first ones of the record, so the figure is the
/// same for the same record).
pub const CURVES_PER_CLASS: usize = 3;

/// Classes whose close courses are drawn, in drawing order (the held ones on top).
const CURVE_CLASSES: [AttemptOutcome; 5] = [
    AttemptOutcome::ClosedOnAir,
    AttemptOutcome::ShutOnLift,
    AttemptOutcome::RodeOver,
    AttemptOutcome::SqueezedThenLost,
    AttemptOutcome::Held,
];

/// Line and bar colour of an outcome class (always drawn with its letter as well).
pub fn outcome_colour(o: AttemptOutcome) -> &'static str {
    match o {
        AttemptOutcome::NoContact => "#888888",
        AttemptOutcome::FeedbackTimeout => "#3465a4",
        AttemptOutcome::OneFinger => "#2a9d8f",
        AttemptOutcome::RodeOver => "#8e44ad",
        AttemptOutcome::ClosedOnAir => "#b0413e",
        AttemptOutcome::ShutOnLift => "#e07b39",
        AttemptOutcome::SqueezedThenLost => "#d99a1e",
        AttemptOutcome::Held => "#3a7d44",
    }
}

/// The whole report figure. `close_dt_s` is the spacing of the recorded d1 + d2 values during
/// the close (`CLOSE_TRACE_EVERY` sample periods).
pub fn report_svg(title: &str, tasks: &[TaskRecord], summary: &Summary, close_dt_s: f64) -> String {
    let (w, h) = (820.0, 660.0);
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="20" y="24" font-size="15" font-weight="bold">{}</text>"#,
        esc(title)
    );
    histogram(&mut o, tasks);
    confusion_matrix(&mut o, &summary.confusion);
    outcome_bars(&mut o, summary);
    close_courses(&mut o, tasks, close_dt_s);
    o.push_str("</svg>\n");
    o
}

/// Task-time histogram (successful tasks stacked under the others).
fn histogram(o: &mut String, tasks: &[TaskRecord]) {
    let (x0, y0, pw, ph) = (60.0, 50.0, 440.0, 250.0);
    let max_t = tasks
        .iter()
        .map(|t| t.outcome.time_s)
        .filter(|t| t.is_finite())
        .fold(0.0_f64, f64::max)
        .max(1.0);
    let bw = bin_width(max_t);
    let nb = (max_t / bw).floor() as usize + 1;
    let mut ok = vec![0u32; nb];
    let mut bad = vec![0u32; nb];
    for t in tasks {
        // `as usize` saturates (NaN and negatives to 0), so any stored time lands in a bin.
        let b = ((t.outcome.time_s / bw).floor() as usize).min(nb - 1);
        if t.outcome.success() == Some(true) {
            ok[b] += 1;
        } else {
            bad[b] += 1;
        }
    }
    let top = (0..nb).map(|i| ok[i] + bad[i]).max().unwrap_or(1).max(1) as f64;
    axes(o, x0, y0, pw, ph);
    let bar = pw / nb as f64;
    for i in 0..nb {
        let x = x0 + i as f64 * bar;
        let hb = ph * bad[i] as f64 / top;
        let hk = ph * ok[i] as f64 / top;
        if ok[i] > 0 {
            let _ = writeln!(
                o,
                r##"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{hk:.1}" fill="#3a7d44"/>"##,
                y0 + ph - hk,
                (bar - 1.0).max(0.5)
            );
        }
        if bad[i] > 0 {
            let _ = writeln!(
                o,
                r##"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{hb:.1}" fill="#b0413e"/>"##,
                y0 + ph - hk - hb,
                (bar - 1.0).max(0.5)
            );
        }
    }
    let ticks = (nb / 6).max(1);
    for i in (0..=nb).step_by(ticks) {
        let x = x0 + i as f64 * bar;
        let _ = writeln!(
            o,
            r#"<text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"#,
            y0 + ph + 16.0,
            i as f64 * bw
        );
    }
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle">task time [s] (green: one bolt placed; red: not)</text>"#,
        x0 + pw / 2.0,
        y0 + ph + 34.0
    );
    y_ends(o, x0, y0, ph, &top.to_string(), "0");
    let _ = writeln!(
        o,
        r#"<text x="18" y="{}" transform="rotate(-90 18 {})" text-anchor="middle">tasks</text>"#,
        y0 + ph / 2.0,
        y0 + ph / 2.0
    );
}

/// The in-pipeline confusion matrix (rows true count, columns estimated).
fn confusion_matrix(o: &mut String, confusion: &Confusion) {
    let (cx, cy, cell) = (590.0, 80.0, 60.0);
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle">estimated</text>"#,
        cx + 1.5 * cell,
        cy - 22.0
    );
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" transform="rotate(-90 {} {})" text-anchor="middle">true count</text>"#,
        cx - 34.0,
        cy + 1.5 * cell,
        cx - 34.0,
        cy + 1.5 * cell
    );
    let names = ["0", "1", "2+"];
    for (j, name) in names.iter().enumerate() {
        let _ = writeln!(
            o,
            r#"<text x="{}" y="{}" text-anchor="middle">{name}</text><text x="{}" y="{}" text-anchor="end">{name}</text>"#,
            cx + (j as f64 + 0.5) * cell,
            cy - 6.0,
            cx - 6.0,
            cy + (j as f64 + 0.5) * cell + 4.0
        );
    }
    for (i, row) in confusion.0.iter().enumerate() {
        let total: u64 = row.iter().sum();
        for (j, &n) in row.iter().enumerate() {
            let f = if total > 0 {
                n as f64 / total as f64
            } else {
                0.0
            };
            let shade = (255.0 - 190.0 * f) as u8;
            let _ = writeln!(
                o,
                r##"<rect x="{}" y="{}" width="{cell}" height="{cell}" fill="rgb({shade},{shade},255)" stroke="#555"/><text x="{}" y="{}" text-anchor="middle" font-size="15">{n}</text>"##,
                cx + j as f64 * cell,
                cy + i as f64 * cell,
                cx + (j as f64 + 0.5) * cell,
                cy + (i as f64 + 0.5) * cell + 5.0
            );
        }
    }
    let acc = confusion
        .accuracy()
        .map_or("no estimates".to_string(), |a| {
            format!("accuracy {:.1} % of {}", a * 100.0, confusion.total())
        });
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle">{acc}</text>"#,
        cx + 1.5 * cell,
        cy + 3.0 * cell + 24.0
    );
}

/// Bin width for a histogram of values up to `max` in at most ~30 bins.
/// The x and y axes of a plot whose top left corner is (`x0`, `y0`), `pw` wide and `ph` high.
fn axes(o: &mut String, x0: f64, y0: f64, pw: f64, ph: f64) {
    let _ = writeln!(
        o,
        r##"<line x1="{x0}" y1="{}" x2="{}" y2="{}" stroke="#333"/><line x1="{x0}" y1="{y0}" x2="{x0}" y2="{}" stroke="#333"/>"##,
        y0 + ph,
        x0 + pw,
        y0 + ph,
        y0 + ph
    );
}

/// The labels at the top and the bottom of the y axis of that plot.
fn y_ends(o: &mut String, x0: f64, y0: f64, ph: f64, top: &str, bottom: &str) {
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="end">{top}</text><text x="{}" y="{}" text-anchor="end">{bottom}</text>"#,
        x0 - 6.0,
        y0 + 10.0,
        x0 - 6.0,
        y0 + ph
    );
}

/// A round bin width giving at most 30 bins up to `max` (at most 31 however large the finite
/// `max`: a task time of 1e300 s draws 1e299 s bins, not 1e300 of them).
fn bin_width(max: f64) -> f64 {
    [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        .into_iter()
        .find(|w| max / w <= 30.0)
        .unwrap_or_else(|| {
            let step = 10f64.powf((max / 30.0).log10().floor());
            [1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .map(|k| k * step)
                .find(|w| max / w <= 30.0)
                .unwrap_or(10.0 * step)
        })
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One horizontal bar per outcome class, labelled with its letter, name and count; the hold
/// rate above.
fn outcome_bars(o: &mut String, s: &Summary) {
    let (x0, y0, pw, row) = (150.0, 400.0, 220.0, 26.0);
    let n = &s.outcomes;
    let head = match s.hold_rate {
        Some(r) => format!(
            "attempts by outcome: {} ({} with contact), held after the lift {:.1} %",
            n.total(),
            n.with_contact(),
            r * 100.0
        ),
        None => format!("attempts by outcome: {}", n.total()),
    };
    let _ = writeln!(
        o,
        r#"<text x="20" y="{}" font-weight="bold">{head}</text>"#,
        y0 - 18.0
    );
    let top = AttemptOutcome::ALL
        .iter()
        .map(|&c| n.get(c))
        .max()
        .unwrap_or(0)
        .max(1) as f64;
    for (i, &c) in AttemptOutcome::ALL.iter().enumerate() {
        let y = y0 + i as f64 * row;
        let k = n.get(c);
        let bw = pw * k as f64 / top;
        let _ = writeln!(
            o,
            r#"<text x="{}" y="{}" text-anchor="end">{} {}</text>"#,
            x0 - 8.0,
            y + 15.0,
            c.letter(),
            esc(c.name())
        );
        let _ = writeln!(
            o,
            r#"<rect x="{x0}" y="{y}" width="{bw:.1}" height="{}" fill="{}"><title>{}: {k}</title></rect>"#,
            row - 6.0,
            outcome_colour(c),
            esc(c.name())
        );
        let _ = writeln!(
            o,
            r#"<text x="{:.1}" y="{}">{k}</text>"#,
            x0 + bw + 5.0,
            y + 15.0
        );
    }
}

/// d1 + d2 during the close of the first [`CURVES_PER_CLASS`] attempts of each class that
/// closed, overlaid; each curve ends in its class letter.
fn close_courses(o: &mut String, tasks: &[TaskRecord], dt: f64) {
    let (x0, y0, pw, ph) = (470.0, 390.0, 320.0, 180.0);
    let mut curves: Vec<(AttemptOutcome, &[f64])> = Vec::new();
    let mut shown = [0usize; CURVE_CLASSES.len()];
    for (k, &class) in CURVE_CLASSES.iter().enumerate() {
        for a in tasks.iter().flat_map(|t| &t.outcome.attempts) {
            if shown[k] == CURVES_PER_CLASS {
                break;
            }
            if a.outcome == Some(class) && a.close_sum_mm.len() >= 2 {
                curves.push((class, &a.close_sum_mm));
                shown[k] += 1;
            }
        }
    }
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle" font-weight="bold">d1 + d2 during the close [mm]</text>"#,
        x0 + pw / 2.0,
        y0 - 8.0
    );
    axes(o, x0, y0, pw, ph);
    if curves.is_empty() {
        let _ = writeln!(
            o,
            r#"<text x="{}" y="{}" text-anchor="middle">no close recorded</text>"#,
            x0 + pw / 2.0,
            y0 + ph / 2.0
        );
        return;
    }
    let values = curves.iter().flat_map(|c| c.1.iter().copied());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let pad = ((hi - lo) * 0.05).max(0.05);
    let (lo, hi) = (lo - pad, hi + pad);
    let t_max = curves
        .iter()
        .map(|c| (c.1.len() - 1) as f64 * dt)
        .fold(0.0, f64::max)
        .max(dt);
    let px = |t: f64| x0 + pw * t / t_max;
    let py = |v: f64| y0 + ph * (hi - v) / (hi - lo);
    for &(class, values) in &curves {
        let points: Vec<String> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| format!("{:.1},{:.1}", px(i as f64 * dt), py(v)))
            .collect();
        let _ = writeln!(
            o,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.5" points="{}"><title>{}</title></polyline>"#,
            outcome_colour(class),
            points.join(" "),
            esc(class.name())
        );
        let (i, v) = (values.len() - 1, values[values.len() - 1]);
        let _ = writeln!(
            o,
            r#"<text x="{:.1}" y="{:.1}" fill="{}" font-weight="bold">{}</text>"#,
            px(i as f64 * dt) + 3.0,
            py(v) + 4.0,
            outcome_colour(class),
            class.letter()
        );
    }
    y_ends(o, x0, y0, ph, &format!("{hi:.2}"), &format!("{lo:.2}"));
    let _ = writeln!(
        o,
        r#"<text x="{x0}" y="{}" text-anchor="middle">0</text><text x="{}" y="{}" text-anchor="middle">{t_max:.2}</text><text x="{}" y="{}" text-anchor="middle">time since the close began [s]</text>"#,
        y0 + ph + 16.0,
        x0 + pw,
        y0 + ph + 16.0,
        x0 + pw / 2.0,
        y0 + ph + 32.0
    );
    // Legend, two columns: class colour, letter, name, curves shown.
    let drawn = CURVE_CLASSES.iter().zip(shown).filter(|c| c.1 > 0);
    for (j, (&class, n)) in drawn.enumerate() {
        let x = x0 - 40.0 + (j % 2) as f64 * 180.0;
        let y = y0 + ph + 54.0 + (j / 2) as f64 * 18.0;
        let label = format!("{} {} ({n})", class.letter(), class.name());
        let _ = writeln!(
            o,
            r#"<line x1="{x:.1}" y1="{}" x2="{:.1}" y2="{}" stroke="{}" stroke-width="3"/><text x="{:.1}" y="{y}">{}</text>"#,
            y - 4.0,
            x + 14.0,
            y - 4.0,
            outcome_colour(class),
            x + 18.0,
            esc(&label)
        );
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn bin_widths_keep_the_bins_few_for_any_finite_time() {
        for max in [1.0, 29.0, 1500.0, 3001.0, 1e15, 1e300, f64::MAX] {
            let w = super::bin_width(max);
            assert!(w > 0.0 && w.is_finite(), "{max}");
            assert!((max / w).floor() <= 30.0, "{max}: {w}");
        }
        assert_eq!(super::bin_width(29.0), 1.0);
        assert_eq!(super::bin_width(3001.0), 200.0);
    }
}
