use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    pub profile: PathBuf,
    /// Change one value, SECTION.KEY=VALUE (TOML value; repeatable), as `campaign --set` does.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Only validate; print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile_set(&args.profile, &args.set)?;
    if !args.quiet {
        println!(
            "# {}: ok (profile hash {})",
            args.profile.display(),
            profile.hash()
        );
        let overhang = ffpick::pipeline::move_stop_overhang_mm(&profile);
        if overhang > 0.0 {
            println!(
                "# note: at the ends of the move-and-stop (move_stop.distance_mm) the fingertips \
                 pass {overhang:.1} mm beyond the walls of the pick bin (rig.bin.size_mm): a bolt \
                 the move shakes loose there can fall outside the bin"
            );
        }
        for m in ffpick::app::teach::geometry::misfits(&profile) {
            println!("# note: workspace: {m} (`ffpick teach --box` grows it around the cell)");
        }
        print!("{}", profile.to_toml());
    }
    Ok(ExitCode::SUCCESS)
}
