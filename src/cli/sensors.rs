//! `ffpick sensors`: the sensor check — a live raw readout of both TK-01s with the fingers free,
//! then per finger and channel the rest, noise and saturation, the frame rate, the link's frame
//! errors and the warnings; `--tare OUT` writes a copy of the profile with `[sensor.tare]`.

use ffpick::app::identify::{sensor_check, write_tare};
use ffpick::rig::Rig;
use ffpick::sensor::CHANNELS;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long)]
    pub profile: PathBuf,
    /// How long to read with the fingers free, s.
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Write the profile with the measured rests as `[sensor.tare]` to this new file.
    #[arg(long, value_name = "OUT")]
    pub tare: Option<PathBuf>,
    /// Print no live readout.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.seconds.is_finite() && (0.2..=600.0).contains(&args.seconds),
        "--seconds must be within 0.2..=600"
    );
    let profile = super::load_profile(&args.profile)?;
    let mut rig: Box<dyn Rig> = ffpick::rigs::open(&profile)?;
    rig.begin_task(0)?;
    eprintln!(
        "sensor check on {}: keep the fingers free for {} s",
        rig.describe(),
        args.seconds
    );
    let every = (0.1 / profile.period_s()).round().max(1.0) as u64;
    let mut n = 0u64;
    let quiet = args.quiet;
    let result = sensor_check(&mut rig, &profile, args.seconds, &mut |s| {
        if !quiet && n.is_multiple_of(every) {
            let [a, b] = s.fingers;
            eprintln!(
                "{:7.3} s  finger 1: t1 {:+5.2}° t2 {:+5.2}° d {:.3} mm | finger 2: t1 {:+5.2}° t2 \
                 {:+5.2}° d {:.3} mm{}",
                s.t,
                a.t1,
                a.t2,
                a.d,
                b.t1,
                b.t2,
                b.d,
                if s.saturated != 0 { "  SATURATED" } else { "" }
            );
        }
        n += 1;
    });
    let health = rig.link_health();
    if let Err(e) = rig.shutdown() {
        eprintln!("warning: rig shutdown: {e}");
    }
    let (report, _) = result?;
    println!("| channel | rest | noise (σ) | min | max | saturated |\n|---|---|---|---|---|---|");
    for (k, c) in report.channels.iter().enumerate() {
        let unit = if k < 4 { "°" } else { " mm" };
        println!(
            "| {} | {:.3}{unit} | {:.4}{unit} | {:.3} | {:.3} | {} of {} |",
            CHANNELS[k], c.mean, c.std, c.min, c.max, c.saturated, report.samples
        );
    }
    println!(
        "{} samples over {:.2} s of rig time: {:.1} Hz (nominal {:.1} Hz)",
        report.samples,
        report.seconds,
        report.rate_hz,
        1.0 / profile.period_s()
    );
    if health.frames_ok > 0 {
        println!(
            "link: {} frames ok, {} malformed, {} out of range, {} dropped, {} missed cycles, \
             jitter p99 {:.2} ms",
            health.frames_ok,
            health.frames_malformed,
            health.frames_out_of_range,
            health.frames_dropped,
            health.missed_cycles,
            health.jitter_p99_ms
        );
    }
    for w in &report.warnings {
        println!("warning: {w}");
    }
    if let Some(out) = &args.tare {
        let date = &ffpick::clock::label_timestamp()[..10];
        let (_, t) = write_tare(&profile, &report, out, date)?;
        println!(
            "wrote {} with [sensor.tare]: finger 1 t1 {:+.3}° t2 {:+.3}° d {:+.3} mm, finger 2 t1 \
             {:+.3}° t2 {:+.3}° d {:+.3} mm",
            out.display(),
            t.finger1.t1_deg,
            t.finger1.t2_deg,
            t.finger1.d_mm,
            t.finger2.t1_deg,
            t.finger2.t2_deg,
            t.finger2.d_mm
        );
    }
    Ok(ExitCode::SUCCESS)
}
