//! Helpers shared by the `files_*` tests: a scratch workspace with a small sim profile whose
//! model path is absolute (so `ffpick` can run with the scratch folder as its working
//! directory), and running the binary there.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

pub fn ffpick_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run ffpick")
}

pub fn spawn_in(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn ffpick")
}

/// [`spawn_in`] with the child's data (heap and private writable mappings) limited to `bytes`
/// (`RLIMIT_DATA`): a reader that tried to hold more fails instead of growing.
pub fn spawn_limited(dir: &Path, args: &[&str], bytes: u64) -> Child {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ffpick"));
    cmd.args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: between fork and exec only setrlimit runs, which is async-signal-safe.
    unsafe {
        cmd.pre_exec(move || {
            let lim = nix::libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if nix::libc::setrlimit(nix::libc::RLIMIT_DATA, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.spawn().expect("spawn ffpick")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// An empty scratch folder holding `p.toml`: the M6 sim profile with 12 bolts, two attempts a
/// task and its model named by absolute path.
pub fn workspace(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let manifest_dir = env!("CARGO_MANIFEST_DIR");
    let p = ffpick::profile::Profile::load(format!("{manifest_dir}/profiles/m6-sim.toml"))
        .unwrap()
        .edited(|r| {
            if let Some(s) = r.rig.sim.as_mut() {
                s.bolts = 12;
            }
            r.campaign.max_attempts = 2;
            r.estimator.model = format!("{manifest_dir}/{}", r.estimator.model);
        })
        .unwrap();
    std::fs::write(root.join("p.toml"), p.to_toml()).unwrap();
    root
}

/// A campaign record `R` in `root` (estimation on, so it keeps traces).
pub fn record(root: &Path, trials: &str) -> PathBuf {
    let o = ffpick_in(
        root,
        &[
            "campaign",
            "--profile",
            "p.toml",
            "--trials",
            trials,
            "--seed",
            "3",
            "--out",
            "R",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    root.join("R")
}

/// Make a FIFO at `path` (no writer ever opens it).
pub fn fifo(path: &Path) {
    let _ = std::fs::remove_file(path);
    nix::unistd::mkfifo(path, nix::sys::stat::Mode::S_IRWXU).unwrap();
}

/// Replace `path` by a symlink to `/dev/zero`.
pub fn dev_zero(path: &Path) {
    let _ = std::fs::remove_file(path);
    std::os::unix::fs::symlink("/dev/zero", path).unwrap();
}

/// Replace `path` by a sparse file one byte over `limit`.
pub fn oversized(path: &Path, limit: u64) {
    let _ = std::fs::remove_file(path);
    let f = std::fs::File::create(path).unwrap();
    f.set_len(limit + 1).unwrap();
}

/// Wait for a child for at most `secs` (killing it then): `None` if it had to be killed.
pub fn wait_bounded(mut child: Child, secs: u64) -> Option<Output> {
    for _ in 0..secs * 20 {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// The manifest's `file` entries of dataset `name` in `root`.
pub fn manifest_files(root: &Path, name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(
        root.join("recordings/datasets")
            .join(name)
            .join("manifest.jsonl"),
    )
    .unwrap();
    text.lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["file"].as_str().unwrap().to_string()
        })
        .collect()
}

/// The sample CSVs in the dataset folder (not in `discarded/`).
pub fn sample_files(root: &Path, name: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root.join("recordings/datasets").join(name))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv") && !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// A workspace with a record `R` (traces kept), a dataset `D` made from it and a copy of the
/// shipped model: made once, copied for each case.
pub fn template() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let root = workspace("files-inputs-template");
        record(&root, "2");
        let o = ffpick_in(
            &root,
            &["dataset", "add", "--from-campaign", "R", "--dataset", "D"],
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
        let model = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/recordings/models/m6-sim.model.json"
        );
        std::fs::copy(model, root.join("m.json")).unwrap();
        root
    })
    .clone()
}

pub fn copy_of(name: &str) -> PathBuf {
    let to = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&to);
    let ok = std::process::Command::new("cp")
        .args(["-a"])
        .arg(template())
        .arg(&to)
        .status()
        .unwrap()
        .success();
    assert!(ok);
    to
}
