//! `ffpick sim-cobotta` end to end: start it as a process, point a copy of the cobotta profile at
//! the address and symlinks it prints, drive the real client through it, stop it with SIGTERM.

use crate::common::cobotta::{profile_with_links, slack_guarded, spawn_sim_cobotta};
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Rig, SensorStream};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::io::{BufRead, BufReader};
use std::process::Stdio;

#[test]
fn sim_cobotta_serves_the_cobotta_profile_through_its_symlinks() {
    let dir = std::env::temp_dir().join(format!("ffpick-simcobotta-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (text, profile_path, links) = profile_with_links(&dir);
    let mut child = spawn_sim_cobotta(&profile_path, Stdio::null());
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut lines = Vec::new();
    let mut addr = String::new();
    for _ in 0..4 {
        let mut l = String::new();
        out.read_line(&mut l).unwrap();
        if let Some(a) = l.trim().strip_prefix("virtual COBOTTA: b-CAP on ") {
            addr = a.to_string();
        }
        lines.push(l);
    }
    assert!(!addr.is_empty(), "{lines:?}");
    assert!(
        lines[1].contains("(linked as ") && lines[1].contains("tk01-1"),
        "{lines:?}"
    );
    assert!(std::fs::symlink_metadata(&links[0]).unwrap().is_symlink());

    let profile = Profile::from_toml(
        &text.replace(
            "bcap_addr = \"127.0.0.1:5007\"",
            &format!("bcap_addr = \"{addr}\""),
        ),
        &profile_path,
    )
    .unwrap();
    // CI machines are shared: a watchdog with slack (see common::cobotta::SLACK_WATCHDOG_MS).
    let mut rig = slack_guarded(&profile, 250.0);
    let to = rig.pose().translated_local(0.0, 0.0, 5.0);
    rig.servo(to).unwrap();
    // Until the slave cycle has delivered the last set-point (bounded: a busy machine is slow).
    let t0 = std::time::Instant::now();
    while rig.pose().distance_mm(&to) >= 0.01 {
        rig.next_sample().unwrap();
        assert!(t0.elapsed().as_secs() < 5, "{}", rig.pose());
    }
    rig.shutdown().unwrap();

    kill(Pid::from_raw(child.id() as i32), Signal::SIGTERM).unwrap();
    let status = child.wait().unwrap();
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut out, &mut rest);
    assert!(status.success(), "{status} {rest}");
    assert!(rest.contains("virtual COBOTTA stopped"), "{rest}");
    assert!(std::fs::symlink_metadata(&links[0]).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
