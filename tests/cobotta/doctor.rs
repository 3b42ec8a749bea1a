//! `ffpick doctor` against the virtual COBOTTA: every check passes on a ready cell, and a
//! missing port, a closed controller port and a silent sensor are each named with what to do.

use crate::common::cobotta::serve_kinematic;
use crate::common::doctor::{box_within_reach, closed_port, silent_port};
use ffpick::app::doctor::{Check, Verdict, doctor};
use ffpick::hw::virtual_cobotta::{FaultPlan, VirtualCobotta};
use std::time::Duration;

const LISTEN: Duration = Duration::from_millis(600);

fn line<'a>(checks: &'a [Check], what: &str) -> &'a Check {
    checks
        .iter()
        .find(|c| c.what == what)
        .unwrap_or_else(|| panic!("no {what:?} line in {checks:#?}"))
}

/// The port streamed: its frames line is ok, or "too slow" only while the virtual COBOTTA itself
/// fell behind real time (a loaded host; its lateness says so).
fn streams(checks: &[Check], what: &str, server: &VirtualCobotta) {
    let c = line(checks, what);
    let late = server.lateness();
    let slow_server = matches!(&c.verdict, Verdict::Fail(t) if t.contains("too slow"))
        && late.behind_ms > 0.1 * LISTEN.as_secs_f64() * 1e3;
    assert!(c.is_ok() || slow_server, "{c} ({late})");
}

fn fails_with(checks: &[Check], what: &str, says: &str) {
    match &line(checks, what).verdict {
        Verdict::Fail(t) => assert!(t.contains(says), "{what}: {t}"),
        v => panic!("{what}: {v:?}, not a failure"),
    }
}

#[test]
fn doctor_passes_every_check_on_a_ready_cell() {
    let (server, p) = serve_kinematic(FaultPlan::default(), box_within_reach);
    let checks = doctor(&p, LISTEN).unwrap();
    assert_eq!(checks.len(), 9, "{checks:#?}");
    for c in &checks {
        if c.what.ends_with("frames") {
            streams(&checks, &c.what, &server);
        } else {
            assert!(c.is_ok(), "{c}");
        }
    }
    assert!(
        line(&checks, "gripper")
            .to_string()
            .contains("jaws at 30.0 mm")
    );
}

#[test]
fn doctor_names_a_missing_port_and_exits_non_zero() {
    let (_server, p) = serve_kinematic(FaultPlan::default(), |raw| {
        box_within_reach(raw);
        raw.rig.cobotta.as_mut().unwrap().sensor_ports[1] = "/nonexistent/tk01-2".into();
    });
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("doctor-missing");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cell.toml");
    std::fs::write(&path, p.to_toml()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["doctor", "--listen-s", "0.6", "--profile"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines.iter().any(|l| l.starts_with("TK-01 2 port")
            && l.contains("FAIL: /nonexistent/tk01-2 does not exist")
            && l.contains("rig.cobotta.sensor_ports[1]")),
        "{text}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("TK-01 2 frames") && l.contains("skipped")),
        "{text}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("TK-01 1 frames") && !l.contains("no frames")),
        "{text}"
    );
    assert!(text.ends_with(" of 9 checks not ok\n"), "{text}");
}

#[test]
fn doctor_names_a_closed_controller_port() {
    let addr = closed_port();
    let (server, p) = serve_kinematic(FaultPlan::default(), |raw| {
        raw.rig.cobotta.as_mut().unwrap().bcap_addr = addr.clone();
    });
    let checks = doctor(&p, LISTEN).unwrap();
    fails_with(&checks, "controller", &format!("cannot connect to {addr}"));
    fails_with(&checks, "controller", "rig.cobotta.bcap_addr");
    for what in ["b-CAP session", "arm", "gripper"] {
        assert!(
            matches!(line(&checks, what).verdict, Verdict::Skipped(_)),
            "{what}: {checks:#?}"
        );
    }
    // The sensors stream all the same; the shipped box is wider than the arm reaches.
    streams(&checks, "TK-01 1 frames", &server);
    fails_with(&checks, "workspace", "corner (340, 180) mm is 384.7 mm");
}

#[test]
fn doctor_names_a_sensor_with_no_frames() {
    let silent = silent_port();
    let (server, p) = serve_kinematic(FaultPlan::default(), |raw| {
        box_within_reach(raw);
        raw.rig.cobotta.as_mut().unwrap().sensor_ports[0] = silent.path.display().to_string();
    });
    let checks = doctor(&p, LISTEN).unwrap();
    assert!(line(&checks, "TK-01 1 port").is_ok(), "{checks:#?}");
    fails_with(&checks, "TK-01 1 frames", "no frames in ");
    fails_with(&checks, "TK-01 1 frames", "rig.cobotta.baud");
    streams(&checks, "TK-01 2 frames", &server);
    assert!(line(&checks, "arm").is_ok(), "{checks:#?}");
}
