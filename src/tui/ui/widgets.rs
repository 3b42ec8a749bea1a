//! Small text-first building blocks: gauges and matrices that read without colour.

use crate::pipeline::AttemptOutcome;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};

/// A horizontal bar of `width` cells for `v` in `[lo, hi]`. With `origin` inside the range the
/// bar grows from it (tilts grow from 0); `mark` puts a `┃` at a value (a threshold).
pub fn bar(
    v: f64,
    lo: f64,
    hi: f64,
    width: usize,
    origin: Option<f64>,
    mark: Option<f64>,
) -> String {
    if width == 0 || hi <= lo {
        return String::new();
    }
    let cell = |x: f64| -> usize {
        let f = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
        ((f * width as f64).round() as usize).min(width)
    };
    let o = cell(origin.unwrap_or(lo));
    let p = cell(v);
    let (a, b) = if p >= o { (o, p) } else { (p, o) };
    let m = mark.map(|x| cell(x).min(width - 1));
    let oc = origin.map(|_| o.min(width - 1));
    (0..width)
        .map(|i| {
            if Some(i) == m || (Some(i) == oc && m.is_none()) {
                '┃'
            } else if i >= a && i < b {
                '█'
            } else {
                '░'
            }
        })
        .collect()
}

/// A 3×3 confusion matrix (rows true 0, 1, 2+; columns estimated) as text lines.
pub fn confusion_lines<T: Copy + Into<u64>>(m: &[[T; 3]; 3]) -> Vec<Line<'static>> {
    let m = m.map(|row| row.map(Into::into));
    let head = Style::default().add_modifier(Modifier::BOLD);
    let mut out = vec![Line::from(Span::styled(
        "true\\est     0     1    2+  recall",
        head,
    ))];
    for (r, row) in m.iter().enumerate() {
        let n: u64 = row.iter().sum();
        let recall = if n > 0 {
            format!("{:5.0} %", row[r] as f64 * 100.0 / n as f64)
        } else {
            "    -  ".to_string()
        };
        let label = ["0", "1", "2+"][r];
        // Brackets mark the diagonal (correct) cells.
        let cells: String = row
            .iter()
            .enumerate()
            .map(|(c, v)| {
                if c == r {
                    format!(" [{v:>3}]")
                } else {
                    format!("  {v:>3} ")
                }
            })
            .collect();
        out.push(Line::from(format!("  {label:<4}  {cells} {recall}")));
    }
    out
}

/// Colour of an attempt outcome; always shown with its letter, never alone.
pub fn outcome_style(o: AttemptOutcome) -> Style {
    let c = match o {
        AttemptOutcome::NoContact => Color::DarkGray,
        AttemptOutcome::FeedbackTimeout => Color::Blue,
        AttemptOutcome::OneFinger => Color::Cyan,
        AttemptOutcome::RodeOver => Color::Magenta,
        AttemptOutcome::ClosedOnAir => Color::Red,
        AttemptOutcome::ShutOnLift => Color::LightRed,
        AttemptOutcome::SqueezedThenLost => Color::Yellow,
        AttemptOutcome::Held => Color::Green,
    };
    Style::default().fg(c).add_modifier(Modifier::BOLD)
}

pub fn pct(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{:.1} %", x * 100.0))
}

pub fn duration(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

/// `text` in at most `width` columns (characters): whole with `tail` after it if that fits,
/// else cut with `cut` at the end (so a cut is never silent).
pub fn fit(text: &str, width: usize, cut: &str, tail: &str) -> String {
    let n = text.chars().count();
    if n + tail.chars().count() <= width {
        return format!("{text}{tail}");
    }
    if n <= width && tail.is_empty() {
        return text.to_string();
    }
    let keep = width.saturating_sub(cut.chars().count());
    let mut out: String = text.chars().take(keep).collect();
    out.push_str(cut);
    out.chars().take(width).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cut_text_says_so() {
        assert_eq!(fit("abc", 10, "…", "!"), "abc!");
        assert_eq!(fit("abcdefghij", 10, "…", ""), "abcdefghij");
        assert_eq!(fit("abcdefghijk", 10, " … (m)", ""), "abcd … (m)");
        assert_eq!(fit("abcdefghij", 10, "…", "!"), "abcdefghi…");
    }

    #[test]
    fn bars_grow_from_their_origin() {
        assert_eq!(bar(0.0, -4.0, 4.0, 8, Some(0.0), None), "░░░░┃░░░");
        assert_eq!(bar(2.0, -4.0, 4.0, 8, Some(0.0), None), "░░░░┃█░░");
        assert_eq!(bar(-4.0, -4.0, 4.0, 8, Some(0.0), None), "████┃░░░");
        assert_eq!(bar(1.0, 0.0, 2.0, 4, None, Some(1.5)), "██░┃");
    }
}
