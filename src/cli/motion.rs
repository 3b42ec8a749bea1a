//! `ffpick move`: one technician's move of the profile's arm, for scripts.

use ffpick::app::motion;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["to", "retract", "by", "open", "close"])))]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long)]
    pub profile: PathBuf,
    /// Go to a named pose: "home" (`cell.home_mm`) or "capture-start" (the move-and-stop's
    /// start over the pick bin).
    #[arg(long, value_name = "POSE")]
    pub to: Option<String>,
    /// Straight up to the approach height, then level the hand (also after a fault).
    #[arg(long)]
    pub retract: bool,
    /// Move by dx,dy,dz mm in the base frame at the jog speed.
    #[arg(long, value_name = "DX,DY,DZ", allow_hyphen_values = true)]
    pub by: Option<String>,
    /// Open the jaws to `grasp.open_width_mm`.
    #[arg(long)]
    pub open: bool,
    /// Close the jaws in force mode.
    #[arg(long)]
    pub close: bool,
}

/// "dx,dy,dz" as three finite numbers.
pub fn parse_triple(s: &str) -> anyhow::Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("{s:?}: {e}; expected three numbers dx,dy,dz"))?;
    match v.as_slice() {
        [a, b, c] if v.iter().all(|x| x.is_finite()) => Ok([*a, *b, *c]),
        _ => anyhow::bail!("{s:?}: expected three finite numbers dx,dy,dz"),
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    let by = args.by.as_deref().map(parse_triple).transpose()?;
    let mut rig = ffpick::rigs::open(&profile)?;
    let r = (|| -> Result<String, ffpick::app::AppError> {
        let rig = rig.as_mut();
        let moved = match (args.to.as_deref(), args.retract, by) {
            (Some("home"), ..) => motion::home(rig, &profile)?,
            (Some("capture-start"), ..) => motion::to_capture_start(rig, &profile)?,
            (Some(_), ..) => return Err(ffpick::app::AppError::Unavailable("that --to pose")),
            (None, true, _) => motion::retract(rig, &profile)?,
            (None, false, Some(d)) => motion::move_by(rig, &profile, d)?,
            (None, false, None) if args.open => {
                motion::open(rig, &profile)?;
                return Ok(format!("jaws open at {:.1} mm", rig.jaw_width()));
            }
            (None, false, None) => {
                motion::close(rig, &profile)?;
                return Ok(format!("jaws closed at {:.1} mm", rig.jaw_width()));
            }
        };
        Ok(format!("moved from {} to {}", moved.from, moved.to))
    })();
    let end = rig.shutdown();
    let line = r?;
    println!("{line}");
    end?;
    Ok(ExitCode::SUCCESS)
}
