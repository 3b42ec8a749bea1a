use anyhow::Context;
use ffpick::estimate::Model;
use ffpick::trace::Trace;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file.
    #[arg(long)]
    pub model: PathBuf,
    /// Trace CSV (t_s,t11,t12,t21,t22,d1,d2).
    #[arg(long)]
    pub trace: PathBuf,
    /// Also check the model against this profile (band, channels, rate, excitation, object).
    #[arg(long)]
    pub profile: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let model = Model::load(&args.model)?;
    if let Some(p) = &args.profile {
        model.check_compatible(&super::load_profile(p)?)?;
    }
    let text = ffpick::fsio::read_text(&args.trace, ffpick::fsio::FileKind::Trace)?;
    // Dataset sample files name their object; a mismatch is a wrong model, not a prediction.
    if let Some(obj) = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# object: "))
    {
        anyhow::ensure!(
            obj.trim() == model.object,
            "{} holds a {} sample but {} was trained for {}",
            args.trace.display(),
            ffpick::fsio::quote(obj.trim()),
            args.model.display(),
            model.object
        );
    }
    let trace = Trace::from_csv(&text).with_context(|| format!("{}", args.trace.display()))?;
    let ex = model
        .explain(&trace)
        .with_context(|| format!("{}", args.trace.display()))?;
    let v = ex.vote;
    let mut out = String::new();
    use std::fmt::Write as _;
    writeln!(
        out,
        "estimate: {} bolt{}{}",
        v.class,
        if v.class == 1 { "" } else { "s" },
        if v.class == 2 { " (two or more)" } else { "" }
    )?;
    writeln!(
        out,
        "votes: 0 bolts {}, 1 bolt {}, 2 bolts {}",
        v.votes[0], v.votes[1], v.votes[2]
    )?;
    for (pair, f) in &ex.decisions {
        let winner = if *f >= 0.0 { pair[0] } else { pair[1] };
        writeln!(out, "  {} vs {}: {f:+.3} -> {winner}", pair[0], pair[1])?;
    }
    writeln!(
        out,
        "evidence: {:.3} (largest |decision + rho|; near 0 the trace is unlike the training set)",
        ex.evidence
    )?;
    writeln!(
        out,
        "model: {} {}, {}–{} Hz on {}",
        model.object,
        args.model.display(),
        model.features.band_hz[0],
        model.features.band_hz[1],
        model.features.channels.join(",")
    )?;
    // A closed pipe (`| head -1`) is the reader's choice, not an error worth a panic.
    let _ = std::io::Write::write_all(&mut std::io::stdout(), out.as_bytes());
    Ok(ExitCode::SUCCESS)
}
