//! The real binary in a pseudo-terminal (80×24): take one capture sample on the simulated rig,
//! run a 3-task campaign to its end, quit with `q`, then check what it wrote. The TUI's log file
//! (its UI thread logs each event it applies) tells the test when to press the next key, so no
//! step depends on wall-clock timing; the bounds below only catch a hang.

use ffpick::records;
use nix::pty::{Winsize, openpty};
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const HANG: Duration = Duration::from_secs(300);

fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
    let t = Instant::now();
    while !cond() {
        assert!(t.elapsed() < HANG, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn log_has(dir: &Path, needle: &str) -> bool {
    std::fs::read_to_string(dir.join("recordings/logs/ffpick.log"))
        .is_ok_and(|t| t.contains(needle))
}

/// `ffpick tui` on the shipped M6 profile in an 80×24 pseudo-terminal run from `work`: the
/// child, the terminal's input, and everything it has drawn so far (read by a thread).
fn spawn_tui(root: &Path, work: &Path) -> (Child, File, Arc<Mutex<Vec<u8>>>) {
    let pty = openpty(
        &Winsize {
            ws_row: 24,
            ws_col: 80,
            ws_xpixel: 0,
            ws_ypixel: 0,
        },
        None,
    )
    .unwrap();
    let slave = pty.slave;
    let child = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["tui", "--profile"])
        .arg(root.join("profiles/m6-sim.toml"))
        .current_dir(work)
        .env("TERM", "xterm-256color")
        .env("FFPICK_LOG", "info")
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave))
        .spawn()
        .unwrap();
    let keys = File::from(pty.master.try_clone().unwrap());
    let screen = Arc::new(Mutex::new(Vec::<u8>::new()));
    {
        let screen = screen.clone();
        let mut out = File::from(pty.master);
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = out.read(&mut buf) {
                if n == 0 {
                    break;
                }
                screen.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        });
    }
    (child, keys, screen)
}

#[test]
fn capture_then_a_three_task_campaign_in_a_pty() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let work = std::env::temp_dir().join(format!("ffpick-tui-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(work.join("recordings/models")).unwrap();
    // The shipped model, so the campaign runs the paper's full condition (with estimation); the
    // dataset starts empty so the capture sample is the only one.
    let model = "recordings/models/m6-sim.model.json";
    std::fs::copy(root.join(model), work.join(model)).unwrap();

    let (mut child, mut keys, screen) = spawn_tui(&root, &work);
    let mut press = |s: &str| {
        keys.write_all(s.as_bytes()).unwrap();
        keys.flush().unwrap();
        // One key at a time, as a person types.
        std::thread::sleep(Duration::from_millis(30));
    };

    wait_for("the dataset, the model and the rig", || {
        log_has(&work, "ui: dataset m6-sim")
            && log_has(&work, "ui: model")
            && log_has(&work, "ui: rig ready")
    });
    press("3");
    press(" ");
    wait_for("the capture", || log_has(&work, "ui: captured"));

    press("5");
    press("n");
    for _ in 0..6 {
        press("\x7f");
    }
    press("3");
    press("\r");
    press("s");
    wait_for("the campaign", || {
        log_has(&work, "ui: campaign finished") || log_has(&work, "failed:")
    });
    assert!(
        !log_has(&work, "failed:"),
        "{}",
        std::fs::read_to_string(work.join("recordings/logs/ffpick.log")).unwrap()
    );
    press("q");
    let t = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(t.elapsed() < HANG, "q did not quit");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "exit {status:?}");
    assert!(
        log_has(&work, "rig worker stopped"),
        "the rig was shut down"
    );
    let out = String::from_utf8_lossy(&screen.lock().unwrap()).to_string();
    assert!(out.contains("\x1b[?1049l"), "the alternate screen was left");

    // One sample in the dataset, in the plan's first cell.
    let manifest =
        std::fs::read_to_string(work.join("recordings/datasets/m6-sim/manifest.jsonl")).unwrap();
    assert_eq!(manifest.lines().count(), 1, "{manifest}");
    assert!(manifest.contains("\"count\":0"), "{manifest}");

    // A complete 3-task record in the format `ffpick campaign` writes.
    let dirs: Vec<PathBuf> = std::fs::read_dir(work.join("recordings/campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(dirs.len(), 1, "{dirs:?}");
    let rec = records::open(&dirs[0]).unwrap();
    assert_eq!(rec.tasks.len(), 3);
    assert!(rec.is_complete());
    assert_eq!(rec.manifest.trials, 3);
    assert!(rec.manifest.estimation);
    let model = ffpick::estimate::Model::load(work.join(model)).unwrap();
    use ffpick::counting::CountEstimator;
    assert_eq!(rec.manifest.model_hash, Some(model.model_hash()));
    assert!(rec.manifest.rig.starts_with("sim"), "{}", rec.manifest.rig);
    assert_eq!(
        rec.tasks.iter().map(|t| t.index).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    let summary = std::fs::read_to_string(dirs[0].join(records::SUMMARY_FILE)).unwrap();
    assert!(summary.contains("\"complete\": true"), "{summary}");
    // Replaying its first task on a fresh simulated rig gives the same bytes: the TUI's shared,
    // tapped rig (which had just taken a capture sample) changed nothing. (One task keeps the
    // test short; `ffpick replay` checks whole records.)
    let mut first = rec.clone();
    first.tasks.truncate(1);
    first.lines.truncate(1);
    let fresh = ffpick::rigs::factory(&rec.profile);
    let verdict = records::replay(
        &first,
        Some(&model),
        &fresh,
        1,
        &ffpick::campaign::CampaignControl::new(),
    )
    .unwrap();
    assert_eq!(verdict.matched, 1, "{:?}", verdict.mismatch);
    assert!(verdict.mismatch.is_none());
    let _ = std::fs::remove_dir_all(&work);
}

/// SIGHUP (a dropped SSH session) while the TUI runs: it ends soon (3 s bound for a loaded
/// machine; the signal backstop ends it at 800 ms at the latest), with the rig shut down or the
/// terminal at least restored.
#[test]
fn sighup_ends_the_tui_with_the_terminal_restored() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let work = std::env::temp_dir().join(format!("ffpick-tui-hup-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let (mut child, _keys, screen) = spawn_tui(&root, &work);
    wait_for("the rig", || log_has(&work, "ui: rig ready"));
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGHUP,
    )
    .unwrap();
    let t = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(3),
            "still running after SIGHUP"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The reader thread may lag the exit a little.
    wait_for("the restore", || {
        String::from_utf8_lossy(&screen.lock().unwrap()).contains("\x1b[?1049l")
    });
    let _ = std::fs::remove_dir_all(&work);
}
