//! Feature extraction + one-vs-one prediction latency of a count model (what the pipeline pays
//! per move-and-stop): `cargo run --release --example estimate_latency [-- MODEL PROFILE]`.
//! Defaults to the shipped M6 model and profile; traces are seeded synthetic ones of the right
//! shape, so the numbers do not depend on the simulation.

use ffpick::estimate::{Model, synthetic};
use ffpick::profile::Profile;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let model_path = args
        .next()
        .unwrap_or_else(|| "recordings/models/m6-sim.model.json".into());
    let profile_path = args.next().unwrap_or_else(|| "profiles/m6-sim.toml".into());
    let profile = Profile::load(&profile_path)?;
    let model = Model::load(&model_path)?;
    model.check_compatible(&profile)?;
    let traces: Vec<_> = (0..64)
        .map(|i| synthetic::trace(&profile, (i % 3) as u32, None, i))
        .collect();
    // Warm-up (FFT plan, caches).
    for t in &traces {
        model.predict(t)?;
    }
    let rounds = 50;
    let mut per_call = Vec::with_capacity(rounds * traces.len());
    for _ in 0..rounds {
        for t in &traces {
            let start = Instant::now();
            std::hint::black_box(model.predict(std::hint::black_box(t))?);
            per_call.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    per_call.sort_by(f64::total_cmp);
    let mean = per_call.iter().sum::<f64>() / per_call.len() as f64;
    let q = |p: f64| per_call[((per_call.len() - 1) as f64 * p) as usize];
    println!(
        "{model_path}: {} features, {} support vectors; predict over {} calls: mean {mean:.1} µs, \
         p50 {:.1} µs, p99 {:.1} µs",
        model.features.channels.len() * (model.scaler.dim() / model.features.channels.len()),
        model.svm.n_support(),
        per_call.len(),
        q(0.5),
        q(0.99)
    );
    Ok(())
}
