//! `ffpick report DIR [--svg FILE]`: the summary of a campaign record, and an SVG with the
//! task-time histogram and the in-pipeline confusion matrix (paper Fig. 15).

use anyhow::Context;
use ffpick::campaign::{Confusion, TaskRecord};
use ffpick::pipeline::Phase;
use ffpick::records;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Campaign record folder.
    pub dir: PathBuf,
    /// Draw the task-time histogram and confusion matrix to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print the summary as JSON (the same line as `ffpick campaign --json`).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let rec = records::open(&args.dir).with_context(|| format!("open {}", args.dir.display()))?;
    let s = rec.summary();
    let m = &rec.manifest;
    if args.json {
        println!("{}", s.to_json_line());
    } else {
        let cond = if m.estimation {
            "5-DoF control + estimation"
        } else {
            "5-DoF control only"
        };
        println!("{}", args.dir.display());
        println!(
            "  {} {} · {} · seed {} · {} of {} tasks{}",
            m.program,
            m.version,
            m.rig,
            m.seed,
            rec.tasks.len(),
            m.trials,
            if rec.is_complete() {
                ""
            } else {
                " (incomplete)"
            }
        );
        println!(
            "  profile hash {} · model {} · started {}",
            m.profile_hash,
            m.model_hash.as_deref().unwrap_or("-"),
            m.created_utc
        );
        print!(
            "{}",
            s.to_text(&format!("{} — {cond}", rec.profile.object().name))
        );
        if !rec.tasks.is_empty() {
            let n = rec.tasks.len() as f64;
            let mut line = String::from("  mean phase times [s]:");
            for p in Phase::ALL {
                let mut t = 0.0;
                for r in &rec.tasks {
                    let mut pt = r.outcome.phase_times;
                    t += *pt.slot(p);
                }
                if t > 0.0 {
                    let _ = write!(line, " {} {:.2}", p.name(), t / n);
                }
            }
            println!("{line}");
        }
    }
    if let Some(path) = &args.svg {
        let title = format!(
            "{} — {} — {} tasks",
            rec.profile.object().name,
            if m.estimation {
                "5-DoF + estimation"
            } else {
                "5-DoF only"
            },
            rec.tasks.len()
        );
        std::fs::write(path, svg(&title, &rec.tasks, &s.confusion))
            .with_context(|| format!("write {}", path.display()))?;
        if !args.json {
            println!("  wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Bin width for a histogram of values up to `max` in at most ~30 bins.
fn bin_width(max: f64) -> f64 {
    [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .find(|w| max / w <= 30.0)
        .unwrap_or(100.0)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Task-time histogram (successful tasks stacked under the others) and the confusion matrix.
pub fn svg(title: &str, tasks: &[TaskRecord], confusion: &Confusion) -> String {
    let (w, h) = (820.0, 360.0);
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

    // Histogram panel.
    let (x0, y0, pw, ph) = (60.0, 50.0, 440.0, 250.0);
    let max_t = tasks
        .iter()
        .map(|t| t.outcome.time_s)
        .fold(0.0_f64, f64::max)
        .max(1.0);
    let bw = bin_width(max_t);
    let nb = (max_t / bw).floor() as usize + 1;
    let mut ok = vec![0u32; nb];
    let mut bad = vec![0u32; nb];
    for t in tasks {
        let b = ((t.outcome.time_s / bw).floor() as usize).min(nb - 1);
        if t.outcome.success() == Some(true) {
            ok[b] += 1;
        } else {
            bad[b] += 1;
        }
    }
    let top = (0..nb).map(|i| ok[i] + bad[i]).max().unwrap_or(1).max(1) as f64;
    let _ = writeln!(
        o,
        r##"<line x1="{x0}" y1="{}" x2="{}" y2="{}" stroke="#333"/><line x1="{x0}" y1="{y0}" x2="{x0}" y2="{}" stroke="#333"/>"##,
        y0 + ph,
        x0 + pw,
        y0 + ph,
        y0 + ph
    );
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
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="end">{top}</text><text x="{}" y="{}" text-anchor="end">0</text>"#,
        x0 - 6.0,
        y0 + 10.0,
        x0 - 6.0,
        y0 + ph
    );
    let _ = writeln!(
        o,
        r#"<text x="18" y="{}" transform="rotate(-90 18 {})" text-anchor="middle">tasks</text>"#,
        y0 + ph / 2.0,
        y0 + ph / 2.0
    );

    // Confusion matrix panel.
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
    o.push_str("</svg>\n");
    o
}
