//! `ffpick doctor --profile P`: check a real cell (controller, b-CAP session, arm, gripper, both
//! TK-01 ports and their frames, the workspace within reach), one line each; exit 1 on any
//! failure.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML) of the cell (its [rig.cobotta] table says where everything is).
    #[arg(long, default_value = "profiles/m6-cobotta.toml")]
    pub profile: PathBuf,
    /// How long each TK-01 port is listened to, s.
    #[arg(long, default_value_t = 2.0)]
    pub listen_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.listen_s.is_finite() && args.listen_s > 0.0 && args.listen_s <= 60.0,
        "--listen-s must be in (0, 60]"
    );
    let profile = super::load_profile(&args.profile)?;
    let checks = ffpick::app::doctor::doctor(&profile, Duration::from_secs_f64(args.listen_s))?;
    for c in &checks {
        println!("{c}");
    }
    let failed = checks.iter().filter(|c| !c.is_ok()).count();
    if failed == 0 {
        println!("all {} checks ok", checks.len());
        Ok(ExitCode::SUCCESS)
    } else {
        println!("{failed} of {} checks not ok", checks.len());
        Ok(ExitCode::FAILURE)
    }
}
