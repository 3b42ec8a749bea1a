//! Every rig goes through the guarded factory (`rigs`): `ffpick sim movestop`, `sim ringing` and
//! the virtual COBOTTA's backing rig refuse a move that leaves the profile's workspace box.

use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, GraspPose, Rig, RigError};
use ffpick::rigs::{Backing, open_backing, open_sim};
use std::path::PathBuf;
use std::process::Command;

/// A copy of m6-sim whose workspace is ±`half` mm in x around the staged grasp's start: the
/// 100 mm move-and-stop leaves it whichever way it goes.
fn narrow_profile(name: &str, half: f64) -> PathBuf {
    let base = Profile::load("profiles/m6-sim.toml").unwrap();
    let mut rig = open_sim(&base).unwrap();
    rig.begin_task(1).unwrap();
    rig.stage_grasp(1, GraspPose::HeadHorizontal).unwrap();
    let x = rig.pose().x;
    let text = std::fs::read_to_string("profiles/m6-sim.toml").unwrap();
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("workspace_min_mm") {
                format!("workspace_min_mm = [{:.1}, -180.0, -5.0]", x - half)
            } else if l.starts_with("workspace_max_mm") {
                format!("workspace_max_mm = [{:.1}, 180.0, 250.0]", x + half)
            } else if let Some(rest) = l.strip_prefix("center_mm = [250.0,") {
                // The bins' centres must lie inside the safety box (profile check): move them
                // to the staging x, which keeps that x (see `sim::staging::staging_pose`).
                format!("center_mm = [{x:.1},{rest}")
            } else {
                l.to_string()
            }
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("ffpick-guarded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n")).unwrap();
    Profile::load(&path).expect("the narrowed profile is valid");
    path
}

fn ffpick(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn sim_movestop_is_guarded() {
    let p = narrow_profile("movestop.toml", 20.0);
    let csv = p.with_extension("csv");
    let (ok, stderr) = ffpick(&[
        "sim",
        "movestop",
        "--profile",
        p.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(!ok, "an unguarded move left the box: {stderr}");
    assert!(stderr.contains("outside the workspace box"), "{stderr}");
}

#[test]
fn sim_ringing_is_guarded() {
    let p = narrow_profile("ringing.toml", 20.0);
    let (ok, stderr) = ffpick(&[
        "sim",
        "ringing",
        "--profile",
        p.to_str().unwrap(),
        "--bolts",
        "0",
    ]);
    assert!(!ok, "an unguarded move left the box: {stderr}");
    assert!(stderr.contains("outside the workspace box"), "{stderr}");
}

#[test]
fn the_virtual_cobottas_backing_rig_is_guarded() {
    let p = Profile::load("profiles/m6-cobotta.toml").unwrap();
    for backing in [Backing::Kinematic, Backing::Sim] {
        let mut rig = open_backing(&p, backing).unwrap();
        let here = rig.pose();
        let outside = Pose {
            x: p.safety().workspace_max_mm[0] + 10.0,
            ..here
        };
        let e = rig.servo(outside).unwrap_err();
        assert!(matches!(e, RigError::Refused(_)), "{backing:?}: {e}");
        rig.servo(here).unwrap();
    }
}
