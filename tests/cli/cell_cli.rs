//! `ffpick move` and `ffpick teach` from the command line: a move refused outside the workspace
//! says why; a teach from a points file shows its diff, writes only when told, comments each
//! taught value and passes `ffpick check`.

use crate::common::run_ok;
use crate::common::world::scratch;
use std::io::Write;
use std::process::{Command, Stdio};

fn ffpick() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ffpick"));
    c.env("SOURCE_DATE_EPOCH", "1798070400"); // 2026-12-24
    c
}

#[test]
fn a_move_runs_and_a_move_out_of_the_box_is_refused_with_the_reason() {
    let out = run_ok(ffpick().args([
        "move",
        "--profile",
        "profiles/m6-sim.toml",
        "--by",
        "0,0,-10",
    ]));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("moved from (224.5, -46.2, 45.0) mm"),
        "{text}"
    );
    assert!(text.contains("to (224.5, -46.2, 35.0) mm"), "{text}");
    let out = ffpick()
        .args([
            "move",
            "--profile",
            "profiles/m6-sim.toml",
            "--by",
            "0,0,-900",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("outside the workspace box"), "{err}");
    let out = ffpick()
        .args(["move", "--profile", "profiles/m6-sim.toml", "--by", "1,2"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected three finite numbers"));
}

/// A turned pick bin's three corners (turned 4°, centre (250, -45), 90 × 70 at the rim z 35: the
/// TCP half a tip, 5 and 2 mm, inside each wall) and the floor, as a technician's points file.
const POINTS: &str = r#"
corner1 = [212.4, -80.71, 35.0, 0.0, 0.0, 4.0]
corner2 = [287.6, -9.29, 35.0, 0.0, 0.0, 4.0]
corner3 = [292.2, -75.13, 35.0, 0.0, 0.0, 4.0]
floor = [250.0, -45.0, -5.0, 0.0, 0.0, 4.0]
"#;

#[test]
fn a_teach_from_points_shows_the_diff_writes_when_told_and_passes_check() {
    let dir = scratch("teach-cli");
    let points = dir.join("cell.points.toml");
    std::fs::write(&points, POINTS).unwrap();
    let out = dir.join("taught.toml");
    let args = |c: &mut Command| {
        c.args([
            "teach",
            "--profile",
            "profiles/m6-cobotta.toml",
            "--box",
            "--points",
        ])
        .arg(&points)
        .arg("--out")
        .arg(&out);
    };
    // Asked, answered no: nothing written.
    let mut c = ffpick();
    args(&mut c);
    let mut child = c
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"n\n").unwrap();
    let o = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("not written"), "{text}");
    assert!(!out.exists());
    // The diff names each taught key.
    assert!(
        text.contains("yaw_deg = 4.0  # taught 2026-12-24"),
        "{text}"
    );
    assert!(
        text.contains("center_mm = [250.0, -45.0, -5.0]  # taught 2026-12-24"),
        "{text}"
    );
    assert!(
        text.contains("workspace: every place a pick goes fits the box"),
        "{text}"
    );
    let mut c = ffpick();
    args(&mut c);
    let o = run_ok(c.arg("--yes"));
    assert!(String::from_utf8_lossy(&o.stdout).contains("wrote"));
    let written = std::fs::read_to_string(&out).unwrap();
    // The rest of the file, comments included, is the shipped profile's.
    assert!(written.contains("kx = 0.02                    # assumption: mm per ° per 5 ms cycle"));
    assert!(written.contains("workspace_min_mm = ["), "{written}");
    run_ok(ffpick().arg("check").arg("--quiet").arg(&out));
}
