//! `ffpick sim-cobotta`'s pty links belong to one instance: a second instance naming the same
//! links is refused and leaves them alone, an instance removes only the links it made, and a
//! stale link left by a killed instance is replaced (the instance holds a lock beside each link, so
//! "stale" means "no live instance holds it", whatever the link leads to).

use crate::common::cobotta::{profile_with_links, spawn_sim_cobotta};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

fn spawn(profile: &Path) -> Child {
    spawn_sim_cobotta(profile, Stdio::piped())
}

type Out = BufReader<std::process::ChildStdout>;

/// Read stdout until the ready line; the two pty paths it printed, and the rest of stdout (kept
/// open: the process prints on its way out).
fn ready(child: &mut Child) -> ([PathBuf; 2], Out) {
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut ptys = Vec::new();
    let mut line = String::new();
    loop {
        line.clear();
        if out.read_line(&mut line).unwrap() == 0 {
            panic!("sim-cobotta ended before it was ready");
        }
        let line = line.trim_end();
        if let Some(rest) = line.strip_prefix("TK-01 finger ") {
            let pty = rest.split(": ").nth(1).unwrap().split(" (").next().unwrap();
            ptys.push(PathBuf::from(pty));
        }
        if line.starts_with("Ctrl-C to stop") {
            break;
        }
    }
    ([ptys[0].clone(), ptys[1].clone()], out)
}

fn wait(child: &mut Child, within: Duration) -> std::process::ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > within {
            let _ = child.kill();
            panic!("still running after {within:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn links_belong_to_the_instance_that_made_them() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sim-cobotta-links");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (_, profile, links) = profile_with_links(&dir);

    // A stale link from a killed instance is replaced.
    std::os::unix::fs::symlink("/nonexistent/pty", &links[0]).unwrap();
    let mut a = spawn(&profile);
    let (ptys, mut rest) = ready(&mut a);
    for (l, p) in links.iter().zip(&ptys) {
        assert_eq!(&std::fs::read_link(l).unwrap(), p);
    }

    // A second instance naming the same links is refused and leaves them alone.
    let b = spawn(&profile);
    let out = b.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("another running instance"), "{stderr}");
    for (l, p) in links.iter().zip(&ptys) {
        assert_eq!(&std::fs::read_link(l).unwrap(), p, "B touched A's link");
    }

    kill(Pid::from_raw(a.id() as i32), Signal::SIGTERM).unwrap();
    let mut tail = String::new();
    std::io::Read::read_to_string(&mut rest, &mut tail).unwrap();
    let status = wait(&mut a, Duration::from_secs(5));
    assert!(status.success(), "{status}: {tail}");
    for l in &links {
        assert!(
            std::fs::symlink_metadata(l).is_err(),
            "{} left",
            l.display()
        );
    }
}

#[test]
fn a_restart_after_kill_9_replaces_the_links_even_when_their_ptys_live_on() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sim-cobotta-kill9");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (_, profile, links) = profile_with_links(&dir);
    let mut a = spawn(&profile);
    let _ = ready(&mut a);
    a.kill().unwrap(); // SIGKILL: no clean-up, the links stay
    a.wait().unwrap();
    // Links that lead to a live file, as after kill -9 when the pty number is reused.
    for l in &links {
        std::fs::remove_file(l).unwrap();
        std::os::unix::fs::symlink("/dev/null", l).unwrap();
    }
    let mut b = spawn(&profile);
    let (ptys, _rest) = ready(&mut b);
    for (l, p) in links.iter().zip(&ptys) {
        assert_eq!(&std::fs::read_link(l).unwrap(), p, "stale link kept");
    }
    kill(Pid::from_raw(b.id() as i32), Signal::SIGTERM).unwrap();
    assert!(wait(&mut b, Duration::from_secs(5)).success());
}
