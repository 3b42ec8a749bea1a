//! Count estimator: spectrum, one-vs-one voting, training, model files and their compatibility
//! checks — all on seeded synthetic traces so they do not depend on the physics simulation.

use ffpick::counting::CountEstimator;
use ffpick::estimate::{self, FeatureExtractor, FeatureSpec, LabelledTrace, Model, Ovo, synthetic};
use ffpick::profile::{Profile, Window};
use ffpick::rig::GraspPose;
use ffpick::rng::Rng;
use ffpick::trace::Trace;

fn profile() -> Profile {
    Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml")).unwrap()
}

/// The paper's plan on synthetic traces: 20 per class, class 1 as 4 poses × 5.
fn synthetic_set(p: &Profile, seed: u64) -> Vec<LabelledTrace> {
    let mut out = Vec::new();
    for i in 0..60u64 {
        let count = (i / 20) as u32;
        let pose = (count == 1).then(|| GraspPose::ALL[((i % 20) / 5) as usize]);
        out.push(LabelledTrace {
            trace: synthetic::trace(p, count, pose, Rng::derive(seed, i)),
            count,
            pose,
            origin: Default::default(),
            seed: Some(i),
            file: format!("synthetic-{i}"),
        });
    }
    out
}

fn sine_trace(n: usize, rate: f64, f: f64, amp: f64, offset: f64) -> Trace {
    let mut tr = Trace::new(1.0 / rate);
    for k in 0..n {
        let t = k as f64 / rate;
        let v = offset + amp * (std::f64::consts::TAU * f * t).sin();
        tr.t.push(t);
        tr.rows.push([0.0, 0.0, v, 0.5 * v, 0.3, 0.3]);
    }
    tr
}

#[test]
fn sinusoid_spectrum_peaks_in_its_bin_with_its_amplitude() {
    for window in [Window::Hann, Window::Rect] {
        let spec = FeatureSpec {
            channels: vec!["t21".into(), "t22".into()],
            band_hz: [2.0, 20.0],
            window,
            window_len: 320,
            sample_rate_hz: 200.0,
        };
        let ex = FeatureExtractor::new(&spec).unwrap();
        // 6.25 Hz = bin 10 of a 320-sample window at 200 Hz; the offset must not leak in.
        let tr = sine_trace(320, 200.0, 6.25, 0.8, 1.7);
        let spectra = ex.spectra(&tr).unwrap();
        for (s, amp) in spectra.iter().zip([0.8, 0.4]) {
            let peak = (0..s.len()).max_by(|&a, &b| s[a].total_cmp(&s[b])).unwrap();
            assert_eq!(peak, 10, "{window:?}");
            assert!((s[10] - amp).abs() < 1e-9, "{window:?}: {} vs {amp}", s[10]);
            assert!(s[0].abs() < 1e-9, "mean not removed: {}", s[0]);
            let leak = if window == Window::Hann {
                amp / 2.0
            } else {
                0.0
            };
            assert!((s[9] - leak).abs() < 1e-9 && (s[11] - leak).abs() < 1e-9);
            assert!(s[20..].iter().all(|v| v.abs() < 1e-9));
        }
        // Features are the band bins 4..=32 of each channel, channel after channel.
        let f = ex.extract(&tr).unwrap();
        assert_eq!(f.len(), 58);
        assert!((f[10 - 4] - 0.8).abs() < 1e-9 && (f[29 + 10 - 4] - 0.4).abs() < 1e-9);
    }
}

#[test]
fn one_vs_one_voting_separates_three_blobs() {
    let centres = [[0.0, 0.0], [3.0, 0.0], [1.5, 2.6]];
    let mut rng = Rng::new(11);
    let mut draw = |n: usize| {
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let k = i % 3;
            x.push(vec![
                centres[k][0] + 0.5 * rng.normal(),
                centres[k][1] + 0.5 * rng.normal(),
            ]);
            y.push(k as u32);
        }
        (x, y)
    };
    let (x, y) = draw(60);
    let ovo = Ovo::fit(&x, &y, 10.0, 0.5).unwrap();
    assert_eq!(ovo.pairs.len(), 3);
    let (xt, yt) = draw(300);
    let mut correct = 0;
    for (q, &k) in xt.iter().zip(&yt) {
        let v = ovo.vote(q);
        assert_eq!(v.votes.iter().sum::<u32>(), 3);
        correct += usize::from(v.class == k);
    }
    assert!(correct >= 285, "{correct}/300");
    // The centres themselves win all their duels.
    for (k, c) in centres.iter().enumerate() {
        let v = ovo.vote(c);
        assert_eq!((v.class, v.votes[k]), (k as u32, 2));
    }
}

#[test]
fn training_on_synthetic_traces_reports_and_predicts() {
    let p = profile();
    let set = synthetic_set(&p, 1);
    let (model, report) = estimate::train(&set, &p, false).unwrap();
    assert_eq!((report.n_train, report.n_test), (45, 15));
    assert_eq!(report.confusion.iter().flatten().sum::<u32>(), 15);
    assert!(report.test_accuracy >= 0.9, "{report:?}");
    assert!(report.cv_accuracy >= 0.9, "{report:?}");
    assert_eq!(
        (report.c, report.gamma),
        (p.estimator().c, p.estimator().gamma)
    );
    // The synthetic classes ring at 8, 11 and 16 Hz: the suggestion must overlap them.
    let [lo, hi] = report.suggested_band_hz;
    assert!(lo < 11.0 && hi > 8.0 && lo >= 0.0, "{lo}–{hi}");
    let json: serde_json::Value = serde_json::to_value(&report).unwrap();
    for key in [
        "test_accuracy",
        "cv_accuracy",
        "confusion",
        "c",
        "gamma",
        "recall",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    // Fresh traces from other seeds.
    let fresh = synthetic_set(&p, 99);
    let ok = fresh
        .iter()
        .filter(|s| model.predict(&s.trace).unwrap().count == s.count)
        .count();
    assert!(ok >= 54, "{ok}/60");
    model.check_compatible(&p).unwrap();
}

#[test]
fn grid_search_picks_from_the_grid_and_is_deterministic() {
    let p = profile();
    let set = synthetic_set(&p, 2);
    let (_, a) = estimate::train(&set, &p, true).unwrap();
    let (_, b) = estimate::train(&set, &p, true).unwrap();
    assert_eq!(a, b);
    assert!(a.searched);
    assert!(estimate::train::C_GRID.contains(&a.c), "{}", a.c);
    assert!(estimate::train::GAMMA_GRID.contains(&a.gamma));
}

#[test]
fn save_then_load_gives_identical_predictions() {
    let p = profile();
    let (model, _) = estimate::train(&synthetic_set(&p, 3), &p, false).unwrap();
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("est-roundtrip.model.json");
    model.save(&path).unwrap();
    let back = Model::load(&path).unwrap();
    assert_eq!(back, model);
    assert_eq!(back.model_hash(), model.model_hash());
    for s in synthetic_set(&p, 4) {
        let a = model.explain(&s.trace).unwrap();
        let b = back.explain(&s.trace).unwrap();
        assert_eq!(a, b);
        assert_eq!(model.estimate(&s.trace), back.estimate(&s.trace));
    }
    // A file is versioned: another version is refused by name.
    let text = std::fs::read_to_string(&path).unwrap();
    let other = path.with_file_name("est-v99.model.json");
    std::fs::write(&other, text.replace("\"version\": 1", "\"version\": 99")).unwrap();
    let e = Model::load(&other).unwrap_err().to_string();
    assert!(e.contains("version") && e.contains("99"), "{e}");
    std::fs::write(&other, "{ not json").unwrap();
    assert!(Model::load(&other).is_err());
}

#[test]
fn a_model_for_another_band_channels_or_rate_is_refused_clearly() {
    let p = profile();
    let (model, _) = estimate::train(&synthetic_set(&p, 5), &p, false).unwrap();
    let band = p.edited(|r| r.estimator.band_hz = [2.0, 30.0]).unwrap();
    let e = model.check_compatible(&band).unwrap_err().to_string();
    assert!(
        e.contains("band 2–20 Hz") && e.contains("2–30 Hz") && e.contains("retrain"),
        "{e}"
    );
    let ch = p
        .edited(|r| r.estimator.channels = vec!["t21".into()])
        .unwrap();
    let e = model.check_compatible(&ch).unwrap_err().to_string();
    assert!(
        e.contains("channels t21,t22") && e.contains("uses t21;"),
        "{e}"
    );
    let rate = p.edited(|r| r.sensor.period_ms = 4.0).unwrap();
    let e = model.check_compatible(&rate).unwrap_err().to_string();
    assert!(e.contains("200 Hz") && e.contains("250 Hz"), "{e}");
    let obj = Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m3-sim.toml")).unwrap();
    let e = model.check_compatible(&obj).unwrap_err().to_string();
    assert!(e.contains("M6") && e.contains("M3"), "{e}");
    // C and gamma are not features: a profile that only changes them still fits.
    let c = p.edited(|r| r.estimator.c = 100.0).unwrap();
    model.check_compatible(&c).unwrap();
}

#[test]
fn traces_of_the_wrong_shape_are_errors_not_panics() {
    let p = profile();
    let (model, _) = estimate::train(&synthetic_set(&p, 6), &p, false).unwrap();
    let short = sine_trace(100, 200.0, 10.0, 1.0, 0.0);
    assert!(
        model
            .predict(&short)
            .unwrap_err()
            .to_string()
            .contains("100 samples")
    );
    let slow = sine_trace(320, 100.0, 10.0, 1.0, 0.0);
    assert!(
        model
            .predict(&slow)
            .unwrap_err()
            .to_string()
            .contains("100.0 Hz")
    );
    let mut nan = synthetic::trace(&p, 1, None, 1);
    nan.rows[5][2] = f64::NAN;
    assert!(model.predict(&nan).is_err());
    assert!(model.estimate(&Trace::default()).is_err());
}

#[test]
fn shipped_models_fit_their_profiles_and_datasets() {
    let root = env!("CARGO_MANIFEST_DIR");
    for name in ["m6-sim", "m3-sim"] {
        let p = Profile::load(format!("{root}/profiles/{name}.toml")).unwrap();
        let model = Model::load(format!("{root}/{}", p.estimator().model)).unwrap();
        model.check_compatible(&p).unwrap();
        let ds = ffpick::dataset::Dataset::open(
            format!("{root}/{}", ffpick::dataset::DATASETS_DIR),
            &p.estimator().dataset,
        )
        .unwrap();
        let (samples, report) = ds.load().unwrap();
        assert!(report.skipped.is_empty(), "{name}: {report:?}");
        // The paper's 60 staged samples plus 80 from blind picks; M3 also the 89 move-and-stops
        // of an 80-task estimation campaign on seed 21 (`ffpick dataset add --from-campaign`),
        // M6 the 140 of two 60-task ones on seed 21 on piles 5 and 6 (`campaign --pile`).
        let expect = if name == "m3-sim" { 229 } else { 280 };
        assert_eq!(samples.len(), expect, "{name}");
        assert!(ds.plan().is_complete(), "{name}");
        let ok = samples
            .iter()
            .filter(|s| model.predict(&s.trace).unwrap().count == s.count)
            .count();
        assert!(
            ok * 10 >= samples.len() * 9,
            "{name}: {ok}/{}",
            samples.len()
        );
    }
}

#[test]
fn train_cli_prints_the_json_shape_and_estimate_prints_votes() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-m6.model.json");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(args)
            .current_dir(root)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let json = run(&[
        "train",
        "--profile",
        "profiles/m6-sim.toml",
        "--dataset",
        "m6-sim",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    // Staged test split: two of the five staged doubles read as one (README); the held-out picks,
    // what the pipeline sees, are all right.
    assert!(v["test_accuracy"].as_f64().unwrap() >= 0.85, "{v}");
    assert!(v["picked_accuracy"].as_f64().unwrap() >= 0.9, "{v}");
    assert_eq!(v["confusion"].as_array().unwrap().len(), 3);
    assert_eq!(v["c"].as_f64(), Some(10.0));
    // The shipped model is what this command writes.
    let shipped = Model::load(format!("{root}/recordings/models/m6-sim.model.json")).unwrap();
    assert_eq!(Model::load(&out).unwrap(), shipped);
    let text = run(&[
        "estimate",
        "--model",
        out.to_str().unwrap(),
        "--trace",
        "recordings/datasets/m6-sim/0021-c1-p1.csv",
    ]);
    assert!(
        text.contains("estimate: 1 bolt") && text.contains("votes:"),
        "{text}"
    );
}

#[test]
fn spectra_plot_is_an_svg_with_every_class_pose_and_the_band() {
    let p = profile();
    let set = synthetic_set(&p, 7);
    let svg = estimate::plot::spectra_svg(&set, &p, Some([5.0, 17.5])).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // Three class means and four pose means.
    assert_eq!(svg.matches("<polyline").count(), 7);
    for label in [
        "0 bolts (n=20)",
        "1 bolt (n=20)",
        "2 bolts (n=20)",
        "pose 4 (n=5)",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(svg.contains("band 2–20 Hz") && svg.contains("suggested 5.0–17.5 Hz"));
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
}
