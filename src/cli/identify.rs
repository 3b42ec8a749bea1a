//! `ffpick identify`: measure the finger on the rig a profile names and write a new profile with
//! the identified `[finger.<sheet>]` values, the traces it used kept beside it. On the simulation
//! the weight and the gauge are staged; on the COBOTTA the technician is asked for them.

use ffpick::app::AppError;
use ffpick::app::identify::{Stage, identify, stage_on_sim, write_identified};
use ffpick::identify::Identification;
use ffpick::profile::{Profile, RigKind};
use ffpick::rig::Rig;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long)]
    pub profile: PathBuf,
    /// The identified profile to write (must not exist); its record goes to OUT.record/.
    #[arg(long)]
    pub out: PathBuf,
    /// Bolts of the profile's mass weighed between the tips (default: about 20 g of them).
    #[arg(long)]
    pub bolts: Option<u32>,
}

/// Ask the technician on the terminal; Enter goes on.
fn ask(stage: Stage) -> Result<(), AppError> {
    use std::io::BufRead;
    match stage {
        Stage::Weight(g) => eprint!("Hang {g} g (the bolts in a tray) between the tips, Enter: "),
        Stage::Gauge {
            width_mm,
            height_mm,
        } => eprint!(
            "Hold a {width_mm} mm wide, {height_mm} mm high gauge between the open tips, centred \
             on them, Enter: "
        ),
        Stage::Clear => eprint!("Take everything from between the tips, Enter: "),
    }
    let mut line = String::new();
    match std::io::stdin().lock().read_line(&mut line) {
        Ok(n) if n > 0 => Ok(()),
        _ => Err(AppError::Unavailable(
            "the technician's answer (stdin closed)",
        )),
    }
}

fn print(id: &Identification, p: &Profile) {
    let s = p.sheet();
    println!("| value | identified | profile had | from |\n|---|---|---|---|");
    let t2 = &id.t2;
    let from = format!(
        "f {:.2} Hz, ζ {:.3}, fit R² {:.3}",
        t2.natural_hz, t2.zeta, t2.r2
    );
    println!(
        "| t2 stiffness, N·m/rad | {:.4e} | {:.4e} | {from} |",
        t2.stiffness, s.t2_stiffness_nm_per_rad
    );
    println!(
        "| t2 damping, N·m·s/rad | {:.3e} | {:.3e} | {from} |",
        t2.damping, s.t2_damping_nms_per_rad
    );
    println!(
        "| t1 stiffness, N·m/rad | {:.4} | {:.4} | tilt {:.2}° / {:.2}° under {} N on a {} mm gauge |",
        id.t1.stiffness,
        s.t1_stiffness_nm_per_rad,
        id.t1.tilt_deg[0],
        id.t1.tilt_deg[1],
        id.t1.force_n,
        id.t1.gauge_mm
    );
    println!(
        "| d stiffness, N/m | {:.1} | {:.1} | {} g: d1 + d2 {:.3} → {:.3} mm |",
        id.d.stiffness, s.d_stiffness_n_per_m, id.d.mass_g, id.d.empty_sum_mm, id.d.loaded_sum_mm
    );
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    let bolts = args
        .bolts
        .unwrap_or_else(|| (20.0 / profile.object().mass_g).ceil().max(1.0) as u32);
    let result = match profile.rig().kind {
        RigKind::Sim => {
            let mut rig = ffpick::rigs::open_sim(&profile)?;
            rig.begin_task(0)?;
            identify(&mut rig, &profile, bolts, &mut stage_on_sim)
        }
        RigKind::Cobotta => {
            let mut rig: Box<dyn Rig> = ffpick::rigs::open(&profile)?;
            let r = identify(&mut rig, &profile, bolts, &mut |_, s| ask(s));
            if let Err(e) = rig.shutdown() {
                eprintln!("warning: rig shutdown: {e}");
            }
            r
        }
    };
    let (id, traces) = result?;
    print(&id, &profile);
    let date = &ffpick::clock::label_timestamp()[..10];
    let (_, record) = write_identified(&profile, &id, &traces, &args.out, date)?;
    println!("wrote {} (record {})", args.out.display(), record.display());
    Ok(ExitCode::SUCCESS)
}
