//! Chaos on a COBOTTA campaign (the `ffpick campaign` process against an in-process virtual
//! COBOTTA): Ctrl-C / SIGHUP, and every fault of the controller's fault plan. Each ends with the
//! arm halted (Robot_Halt observed, or the controller's watchdog), a clear one-line error, the
//! campaign record intact, and the process gone about a second after the fault became
//! detectable. Bounds are generous (3 s of slack) for a loaded 2-core machine.

use crate::common::cobotta::serve_kinematic;
use ffpick::hw::bcap::E_FAIL;
use ffpick::hw::virtual_cobotta::{FaultPlan, Misbehave, VirtualCobotta};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SLACK: Duration = Duration::from_secs(3);

fn start(faults: FaultPlan, name: &str) -> (VirtualCobotta, PathBuf, PathBuf) {
    let (server, p) = serve_kinematic(faults, |raw| {
        // The profile's loosest sensor watchdog: a loaded machine deschedules threads.
        raw.safety.watchdog_ms = 50.0;
        raw.campaign.trials = 1000;
        raw.campaign.estimation = false;
    });
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("signals-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cobotta.toml");
    std::fs::write(&path, p.to_toml()).unwrap();
    (server, path, dir.join("rec"))
}

fn campaign(profile: &PathBuf, out: &PathBuf) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["campaign", "--profile"])
        .arg(profile)
        .arg("--out")
        .arg(out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Wait (bounded) until the server log has `n` lines starting with `prefix`.
fn wait_log(server: &VirtualCobotta, prefix: &str, n: usize, within: Duration) {
    let t0 = Instant::now();
    while server
        .log()
        .iter()
        .filter(|l| l.starts_with(prefix))
        .count()
        < n
    {
        assert!(t0.elapsed() < within, "{prefix:?} ×{n} never logged");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Signal the child; how long until it is gone (bounded by killing it).
fn signal_and_wait(child: &mut Child, sig: Signal) -> Duration {
    kill(Pid::from_raw(child.id() as i32), sig).unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return t0.elapsed();
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            return t0.elapsed();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn halted_after_signal(server: &VirtualCobotta, from: usize) -> bool {
    let t0 = Instant::now();
    loop {
        let log = server.log();
        if log
            .iter()
            .skip(from)
            .any(|l| l == "Robot_Halt" || l.starts_with("halt:"))
        {
            return true;
        }
        if t0.elapsed() > SLACK {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn ctrl_c_during_a_campaign_halts_and_ends_the_process() {
    let (server, profile, out) = start(FaultPlan::default(), "sigint");
    let mut child = campaign(&profile, &out);
    wait_log(
        &server,
        "Robot_Execute \"slvMove\"",
        20,
        Duration::from_secs(30),
    );
    let at = server.log().len();
    let took = signal_and_wait(&mut child, Signal::SIGINT);
    assert!(took < SLACK, "still running {took:?} after Ctrl-C");
    assert!(halted_after_signal(&server, at), "{:#?}", server.log());
}

#[test]
fn sighup_with_a_wedged_controller_still_ends_the_process_halted() {
    // The controller floods keep-alives from the 30th slvMove on: the client is inside a call
    // when the signal comes.
    let (server, profile, out) = start(
        FaultPlan {
            misbehave: Some((30, Misbehave::KeepaliveFlood)),
            ..FaultPlan::default()
        },
        "sighup",
    );
    let mut child = campaign(&profile, &out);
    wait_log(
        &server,
        "fault: keep-alive flood",
        1,
        Duration::from_secs(30),
    );
    let at = server.log().len();
    let took = signal_and_wait(&mut child, Signal::SIGHUP);
    assert!(took < SLACK, "still running {took:?} after SIGHUP");
    assert!(halted_after_signal(&server, at), "{:#?}", server.log());
}

#[test]
fn every_controller_fault_ends_the_campaign_halted_with_its_record_intact() {
    let misbehave = |how| FaultPlan {
        misbehave: Some((30, how)),
        ..FaultPlan::default()
    };
    // (name, plan, when the fault is detectable after it is logged, what the error says)
    let cases = [
        (
            "flood",
            misbehave(Misbehave::KeepaliveFlood),
            Duration::from_secs(5),
            "keep-alives (the cap)",
        ),
        (
            "serial",
            misbehave(Misbehave::WrongSerial),
            Duration::ZERO,
            "reply carries serial",
        ),
        (
            "trickle",
            misbehave(Misbehave::Trickle),
            Duration::from_millis(500),
            "no reply within 500 ms",
        ),
        (
            "stall",
            FaultPlan {
                stall_after_slv_moves: Some(30),
                ..FaultPlan::default()
            },
            Duration::from_millis(500),
            "no reply within 500 ms",
        ),
        (
            "drop",
            FaultPlan {
                drop_after_slv_moves: Some(30),
                ..FaultPlan::default()
            },
            Duration::ZERO,
            "connection lost",
        ),
        (
            "hresult",
            FaultPlan {
                fail: Some(("slvMove".into(), 30, E_FAIL)),
                ..FaultPlan::default()
            },
            Duration::ZERO,
            "failed: HRESULT 0x80004005",
        ),
        (
            "nan-pose",
            misbehave(Misbehave::ReportPosition([f64::NAN, 0.0, 100.0])),
            Duration::ZERO,
            "reported pose is not 7 finite numbers",
        ),
    ];
    for (name, plan, detectable, says) in cases {
        let (server, profile, out) = start(plan, name);
        let mut child = Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["campaign", "--profile"])
            .arg(&profile)
            .arg("--out")
            .arg(&out)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_log(&server, "fault:", 1, Duration::from_secs(30));
        let t0 = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed() > detectable + Duration::from_secs(20) {
                let _ = child.kill();
                panic!("{name}: still running {:?} after the fault", t0.elapsed());
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let took = t0.elapsed();
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert!(
            took < detectable + SLACK,
            "{name}: gone {took:?} after the fault"
        );
        assert!(!status.success(), "{name}: exit {status}");
        // The fault's own message; on a loaded machine the guard's sensor watchdog may trip
        // first (the arm is halted either way, which is checked below).
        let said = err
            .lines()
            .find(|l| l.starts_with("ffpick: campaign ended: rig fault: "))
            .unwrap_or("");
        assert!(
            (said.contains("rig fault: robot:") && said.contains(says))
                || said.contains("rig fault: sensor watchdog: no fresh sample"),
            "{name}: {err}"
        );
        assert!(said.contains("(task 1, hand at ("), "{name}: {said}");
        assert!(
            err.contains(&format!(
                "finished 0 of 1000 tasks; once the rig is fixed, carry on with: ffpick campaign \
                 --resume {}",
                out.display()
            )),
            "{name}: {err}"
        );
        let log = server.log();
        let f = log.iter().position(|l| l.starts_with("fault:")).unwrap();
        assert!(
            log[f..]
                .iter()
                .any(|l| l == "Robot_Halt" || l.starts_with("halt: watchdog")),
            "{name}: not halted: {log:#?}"
        );
        let rec = ffpick::records::open(&out).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(rec.tasks.is_empty(), "{name}: {} tasks", rec.tasks.len());
        let ended = ffpick::records::ended(&out).unwrap_or_else(|| panic!("{name}: no ended"));
        assert_eq!(ended.fault.task, 0, "{name}");
        assert!(ended.reason.starts_with("rig fault: "), "{name}: {ended:?}");
    }
}
