//! `ffpick report DIR [--svg FILE]`: the summary of a campaign record with its attempts by
//! outcome, and an SVG (drawn by `campaign::plot`) of the task-time histogram, the in-pipeline
//! confusion matrix (paper Fig. 15), the attempts by outcome and the close courses.

use anyhow::Context;
use ffpick::campaign::plot;
use ffpick::pipeline::{CLOSE_TRACE_EVERY, Phase};
use ffpick::records;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Campaign record folder.
    pub dir: PathBuf,
    /// Draw the task-time histogram, confusion matrix, attempts by outcome and close courses
    /// to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print the summary as JSON (the same line as `ffpick campaign --json`).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let rec = records::open(&args.dir).with_context(|| format!("open {}", args.dir.display()))?;
    if let Some(svg) = &args.svg {
        refuse_record_file(&args.dir, svg)?;
    }
    let s = rec.labelled_summary()?;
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
        if let Some(label) = ffpick::rigs::first_run::dry_run_label(&rec.profile) {
            println!("  {label}");
        }
        print!(
            "{}",
            s.to_text(&format!("{} — {cond}", rec.profile.object().name))
        );
        if let Some(from) = &m.scored_from {
            println!("  scored from {from} (a side channel no real controller has)");
        }
        if let Some(e) = records::ended(&args.dir) {
            println!("  campaign ended: {} at {}", e.reason, e.utc);
            println!(
                "  carry on with: ffpick campaign --resume {}",
                args.dir.display()
            );
        }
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
        let close_dt_s = CLOSE_TRACE_EVERY as f64 * rec.profile.period_s();
        std::fs::write(path, plot::report_svg(&title, &rec.tasks, &s, close_dt_s))
            .with_context(|| format!("write {}", path.display()))?;
        if !args.json {
            println!("  wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `--svg` may not name one of the record's own files (`report --svg R/tasks.jsonl` would
/// replace the tasks with a picture): inside the record folder only a new or `.svg` file.
fn refuse_record_file(record: &Path, svg: &Path) -> anyhow::Result<()> {
    let is_svg = svg
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let (Ok(dir), Ok(target)) = (record.canonicalize(), svg.canonicalize()) else {
        return Ok(()); // a new file (or an unreadable record, refused by `open` already)
    };
    anyhow::ensure!(
        is_svg || !target.starts_with(&dir),
        "--svg {} is a file of the campaign record {}; not overwriting it (name a new .svg file)",
        svg.display(),
        record.display()
    );
    Ok(())
}
