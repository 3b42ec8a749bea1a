//! `ffpick teach`: record cell points from the arm (or take them from a points file) and write
//! the taught profile, shown as a diff first.

use ffpick::app::teach::{self, Points, Step};
use std::io::BufRead;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The profile to start from (its rig is the one moved).
    #[arg(long)]
    pub profile: PathBuf,
    /// The taught profile to write (its points are kept beside it in OUT.points.toml).
    #[arg(long)]
    pub out: PathBuf,
    /// Take the points from this file instead of OUT.points.toml (steps given too are recorded
    /// into it).
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Record the hand as the pick bin's first inner corner (at the rim, jaws closed).
    #[arg(long)]
    pub corner1: bool,
    /// … its diagonally opposite corner.
    #[arg(long)]
    pub corner2: bool,
    /// … the corner next to corner 1 along the bin's x (a turned bin).
    #[arg(long)]
    pub corner3: bool,
    /// Descend slowly to the first contact: the pick bin's floor (bin empty under the hand).
    #[arg(long)]
    pub floor: bool,
    #[arg(long = "output-corner1")]
    pub output_corner1: bool,
    #[arg(long = "output-corner2")]
    pub output_corner2: bool,
    #[arg(long = "output-corner3")]
    pub output_corner3: bool,
    #[arg(long = "output-floor")]
    pub output_floor: bool,
    /// Record the hand as the home pose.
    #[arg(long)]
    pub home: bool,
    /// Grow the workspace box around the taught cell (bins, move-and-stop, home).
    #[arg(long = "box")]
    pub grow_box: bool,
    /// Write without asking.
    #[arg(long)]
    pub yes: bool,
}

impl Args {
    fn steps(&self) -> Vec<Step> {
        let on = [
            self.corner1,
            self.corner2,
            self.corner3,
            self.floor,
            self.output_corner1,
            self.output_corner2,
            self.output_corner3,
            self.output_floor,
            self.home,
        ];
        Step::ALL
            .into_iter()
            .zip(on)
            .filter(|(_, o)| *o)
            .map(|(s, _)| s)
            .collect()
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    use anyhow::Context;
    let base = super::load_profile(&args.profile)?;
    let base_text = ffpick::fsio::read_text(&args.profile, ffpick::fsio::FileKind::Profile)
        .with_context(|| format!("read {}", args.profile.display()))?;
    let points_file = args
        .points
        .clone()
        .unwrap_or_else(|| teach::points_path(&args.out));
    let mut pts = Points::load(&points_file)?;
    let steps = args.steps();
    if !steps.is_empty() {
        let mut rig = ffpick::rigs::open(&base)?;
        let recorded = (|| -> Result<(), ffpick::app::AppError> {
            for s in &steps {
                let p = teach::record(rig.as_mut(), &base, *s)?;
                println!("{}: {p}", s.name());
                pts.set(*s, p);
            }
            Ok(())
        })();
        let end = rig.shutdown();
        recorded?;
        end?;
        pts.save(&points_file)?;
        println!("points kept in {}", points_file.display());
    }
    let prop = teach::propose(&base, &base_text, &pts, args.grow_box, &teach::today())?;
    if prop.diff.is_empty() {
        println!("nothing taught differs from {}", args.profile.display());
    } else {
        println!("--- {}\n+++ {}", args.profile.display(), args.out.display());
        print!("{}", prop.diff);
    }
    if prop.misfits.is_empty() {
        println!("workspace: every place a pick goes fits the box");
    } else {
        for m in &prop.misfits {
            println!("workspace: {m}");
        }
        if !args.grow_box {
            println!("workspace: `--box` grows the box around the taught cell");
        }
    }
    if !args.yes {
        eprint!("write {}? [y/N] ", args.out.display());
        let mut line = String::new();
        std::io::stdin().lock().read_line(&mut line)?;
        if !line.trim().eq_ignore_ascii_case("y") {
            println!("not written");
            return Ok(ExitCode::SUCCESS);
        }
    }
    teach::write::save(&args.out, &prop.text)?;
    println!("wrote {} (it passes `ffpick check`)", args.out.display());
    Ok(ExitCode::SUCCESS)
}
