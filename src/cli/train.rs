use anyhow::Context;
use ffpick::app::Workspace;
use ffpick::app::train::{self, TrainOptions};
use ffpick::estimate::{self, TrainReport};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// Dataset folder under recordings/datasets/ (default: the profile's).
    #[arg(long)]
    pub dataset: Option<String>,
    /// Grid-search C and gamma by cross-validation.
    #[arg(long)]
    pub search: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw class-mean spectra with the band marked to this SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write the model here (default: the profile's estimator.model).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Train even on samples from another kind of rig than the profile's (e.g. a sim dataset
    /// for a COBOTTA profile), or from several.
    #[arg(long)]
    pub mixed_rigs: bool,
    /// Train nothing: put the newest kept version of the model (--out, else the profile's)
    /// back, byte for byte.
    #[arg(long, conflicts_with_all = ["dataset", "search", "plot", "mixed_rigs"])]
    pub rollback: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    if args.rollback {
        return rollback(&profile, &args);
    }
    let name = args
        .dataset
        .clone()
        .unwrap_or_else(|| profile.estimator().dataset.clone());
    let opts = TrainOptions {
        dataset: Some(&name),
        search: args.search,
        out: args.out.as_deref(),
        mixed_rigs: args.mixed_rigs,
    };
    let t = train::train_with(&Workspace::default(), &profile, &opts)
        .with_context(|| format!("training on dataset {name}"))?;
    let (samples, report, model, out) = (&t.samples, &t.report, &t.model, &t.path);
    if let Some(plot) = &args.plot {
        let svg = estimate::plot::spectra_svg(samples, &profile, Some(report.suggested_band_hz))?;
        std::fs::write(plot, svg).with_context(|| format!("writing {}", plot.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string(report)?);
    } else {
        print_report(&name, &profile, report);
        println!("model -> {} (hash {})", out.display(), model.content_hash());
        if let Some(kept) = &t.kept {
            println!(
                "previous model kept -> {} (`ffpick train --rollback` puts it back)",
                kept.display()
            );
        }
        if let Some(plot) = &args.plot {
            println!("spectra -> {}", plot.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn rollback(profile: &ffpick::profile::Profile, args: &Args) -> anyhow::Result<ExitCode> {
    let r = train::rollback(profile, args.out.as_deref())?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "model": r.path,
                "restored_from": r.restored_from,
                "set_aside": r.set_aside,
            })
        );
    } else {
        println!(
            "model {} <- {}",
            r.path.display(),
            r.restored_from.display()
        );
        if let Some(aside) = &r.set_aside {
            println!("the replaced model was set aside -> {}", aside.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn print_report(name: &str, profile: &ffpick::profile::Profile, r: &TrainReport) {
    let e = profile.estimator();
    println!(
        "dataset {name}: {} samples (0 bolts {}, 1 bolt {}, 2 bolts {}); {} train / {} test, \
         split seed {}",
        r.per_class.iter().sum::<u32>(),
        r.per_class[0],
        r.per_class[1],
        r.per_class[2],
        r.n_train,
        r.n_test,
        e.split_seed
    );
    println!(
        "features: {} in {}–{} Hz, {:?} window",
        e.channels.join(", "),
        r.band_hz[0],
        r.band_hz[1],
        e.window
    );
    println!(
        "C = {}, gamma = {} ({}); {} support vectors",
        r.c,
        r.gamma,
        if r.searched {
            "grid search"
        } else {
            "from the profile"
        },
        r.n_support
    );
    println!(
        "test accuracy        {} (staged test split)",
        pct(r.test_accuracy)
    );
    match r.picked_accuracy {
        Some(a) => println!(
            "picked accuracy      {} ({} held-out picked samples; {} picked in training)",
            pct(a),
            r.n_picked_test,
            r.n_picked_train
        ),
        None => println!(
            "picked accuracy      - (no held-out picked samples; {} picked in training)",
            r.n_picked_train
        ),
    }
    println!("{}-fold CV accuracy    {}", r.cv_folds, pct(r.cv_accuracy));
    println!(
        "recall               0 bolts {}, 1 bolt {}, 2 bolts {}",
        pct(r.recall[0]),
        pct(r.recall[1]),
        pct(r.recall[2])
    );
    println!("confusion (rows: true count, columns: predicted)");
    println!("         0    1    2");
    for (k, row) in r.confusion.iter().enumerate() {
        println!("    {k}  {:>3}  {:>3}  {:>3}", row[0], row[1], row[2]);
    }
    if let Some(m) = &r.picked_confusion {
        println!("picked confusion (rows: true count, columns: predicted)");
        println!("         0    1    2");
        for (k, row) in m.iter().enumerate() {
            println!("    {k}  {:>3}  {:>3}  {:>3}", row[0], row[1], row[2]);
        }
    }
    println!(
        "suggested band (Fisher score): {:.1}–{:.1} Hz",
        r.suggested_band_hz[0], r.suggested_band_hz[1]
    );
}
