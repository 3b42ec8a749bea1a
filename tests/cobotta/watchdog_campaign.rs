//! A campaign ended by the sensor watchdog (the virtual COBOTTA's world stalls while the arm
//! moves): the record says which fault, in which task and where the hand was; the CLI prints
//! the summary of what finished and the exact `--resume` command; the server's lateness shows
//! it was the server that paused.

use crate::common::cobotta::{cobotta_profile, serve};
use crate::common::slow_rig::StallOnce;
use ffpick::hw::virtual_cobotta::Options;
use ffpick::rigs::kinematic::KinematicRig;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

#[test]
fn a_campaign_ended_by_the_watchdog_records_its_fault_and_prints_the_resume_command() {
    let base = cobotta_profile();
    let stalling = StallOnce {
        inner: KinematicRig::new(&base, KinematicRig::home(&base)),
        at: 600,
        stall: Duration::from_millis(150),
        every: Some(150),
        samples: 0,
    };
    let (server, p) = serve(&base, Box::new(stalling), Options::default(), |raw| {
        raw.safety.watchdog_ms = 50.0;
        raw.campaign.trials = 50;
        raw.campaign.estimation = false;
    });
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("watchdog-campaign");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let profile = dir.join("cobotta.toml");
    std::fs::write(&profile, p.to_toml()).unwrap();
    let out = dir.join("rec");
    let run = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["campaign", "--profile"])
        .arg(&profile)
        .arg("--out")
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert_eq!(run.status.code(), Some(1), "{stdout}\n{stderr}");
    let said = stderr
        .lines()
        .find(|l| l.starts_with("ffpick: campaign ended: rig fault: "))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(said.contains("sensor watchdog: no "), "{said}");
    assert!(said.contains(", hand at ("), "{said}");
    let rec = ffpick::records::open(&out).unwrap();
    let done = rec.tasks.len();
    assert!(done < 50, "{done} tasks");
    assert!(
        stderr.contains(&format!(
            "finished {done} of 50 tasks; once the rig is fixed, carry on with: ffpick campaign \
             --resume {}",
            out.display()
        )),
        "{stderr}"
    );
    // The summary of what finished, on stdout as after a whole campaign.
    assert!(stdout.contains("ended: "), "{stdout}");
    assert!(
        stdout.contains(&format!("record: {}", out.display())),
        "{stdout}"
    );
    let ended = ffpick::records::ended(&out).expect("summary.json says how the run ended");
    assert_eq!(ended.fault.task, done as u64);
    assert!(ended.reason.contains("sensor watchdog: no "), "{ended:?}");
    assert!(ended.fault.hand.z.is_finite());
    // `ffpick report` says so too.
    let report = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .arg("report")
        .arg(&out)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&report.stdout);
    assert!(
        report.contains("campaign ended: rig fault: ") && report.contains("--resume"),
        "{report}"
    );
    // The server paused: its lateness says by how much.
    let late = server.lateness();
    assert!(late.worst_gap_ms >= 150.0, "{late:?}");
}
