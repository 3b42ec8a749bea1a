//! One capture, two front-ends: `ffpick capture` and the TUI's capture service take the sample
//! at the same dataset index with the same seed, so they write the same bytes (sample file and
//! manifest line). `SOURCE_DATE_EPOCH` fixes the label timestamp for both.

mod common;

use ffpick::app::Workspace;
use ffpick::profile::Profile;
use ffpick::rig::{GraspPose, SensorStream};
use ffpick::tui::library_services::RealServices;
use ffpick::tui::rig_handle::{SharedRig, TappedRig};
use ffpick::tui::services::Services;
use ffpick::tui::shared::RunControl;
use std::path::{Path, PathBuf};
use std::process::Command;

const EPOCH: &str = "1700000000";

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("same-bytes-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The dataset's one sample: (file name, file bytes, manifest bytes).
fn only_sample(root: &Path) -> (String, Vec<u8>, String) {
    let dir = root.join("recordings/datasets/m6-sim");
    let manifest = std::fs::read_to_string(dir.join("manifest.jsonl")).unwrap();
    assert_eq!(manifest.lines().count(), 1, "{manifest}");
    let v: serde_json::Value = serde_json::from_str(manifest.trim()).unwrap();
    let file = v["file"].as_str().unwrap().to_string();
    let bytes = std::fs::read(dir.join(&file)).unwrap();
    (file, bytes, manifest)
}

#[test]
fn cli_and_tui_capture_write_identical_samples() {
    // Only this test runs in this binary, so setting the variable cannot race another test.
    unsafe { std::env::set_var("SOURCE_DATE_EPOCH", EPOCH) };
    let profile_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-sim.toml");

    let cli = tmp("cli");
    common::run_ok(
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["capture", "--count", "1", "--pose", "2", "--profile"])
            .arg(&profile_path)
            .current_dir(&cli)
            .env("SOURCE_DATE_EPOCH", EPOCH),
    );

    // The TUI's way: the rig behind its tap and shared handle, a few idle samples read first
    // (the worker polls the rig while it waits for a key), then the capture service.
    let tui = tmp("tui");
    let profile = Profile::load(&profile_path).unwrap();
    let services = RealServices::at(Workspace::at(&tui));
    let (tx, _rx) = std::sync::mpsc::channel();
    let rig = services.open_rig(&profile).unwrap();
    let mut handle = SharedRig::new(TappedRig::new(rig, tx, RunControl::default()));
    for _ in 0..20 {
        handle.next_sample().unwrap();
    }
    let (captured, view) = services
        .capture(&mut handle, &profile, 1, Some(GraspPose::HeadVertical))
        .unwrap();
    assert_eq!(view.total, 1);

    let (cli_file, cli_bytes, cli_manifest) = only_sample(&cli);
    let (tui_file, tui_bytes, tui_manifest) = only_sample(&tui);
    assert_eq!(cli_file, "0001-c1-p2.csv");
    assert_eq!(tui_file, cli_file);
    assert_eq!(captured.id, cli_file);
    let text = String::from_utf8(cli_bytes.clone()).unwrap();
    assert!(
        text.contains("# timestamp: 2023-11-14T22:13:20Z\n"),
        "{text}"
    );
    assert!(text.contains("# origin: staged\n"), "{text}");
    assert!(text.contains("# held: 1\n"), "{text}");
    assert!(
        cli_bytes == tui_bytes,
        "the sample files differ:\n--- cli\n{}\n--- tui\n{}",
        text.lines().take(14).collect::<Vec<_>>().join("\n"),
        String::from_utf8_lossy(&tui_bytes)
            .lines()
            .take(14)
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert_eq!(tui_manifest, cli_manifest);
}
