//! `ffpick campaign --shard K/N` and `ffpick campaign merge` through the built binary on the
//! simulated rig (a small pile, 5-DoF only): three shard processes merged are the unsharded run
//! byte for byte; overlapping, missing, unfinished and foreign shards are refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ffpick(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ffpick"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn fresh_dir(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    root
}

fn ok(o: Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn refused(o: Output) -> String {
    assert!(
        !o.status.success(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A 12-task campaign of the shipped M6 profile on a 12-bolt pile, with `extra` flags.
fn campaign(out: &Path, extra: &[&str]) -> Command {
    let mut c = ffpick(&[
        "campaign",
        "--profile",
        "profiles/m6-sim.toml",
        "--set",
        "rig.sim.bolts=12",
        "--set",
        "campaign.max_attempts=2",
        "--trials",
        "12",
        "--seed",
        "5",
        "--no-estimation",
        "--out",
    ]);
    c.arg(out).args(extra);
    c
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("finished_unix_s");
    v
}

#[test]
fn three_shard_processes_merge_into_the_unsharded_record_byte_for_byte() {
    let root = fresh_dir("shard-cli");
    let whole = root.join("whole");
    let shards: Vec<PathBuf> = (0..3).map(|k| root.join(format!("s{k}"))).collect();
    // The three shards run at once, as three cluster jobs would.
    let running: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(k, dir)| {
            campaign(dir, &["--shard", &format!("{k}/3")])
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    ok(campaign(&whole, &[]).output().unwrap());
    for mut child in running {
        assert!(child.wait().unwrap().success());
    }
    let lines = |d: &Path| std::fs::read_to_string(d.join("tasks.jsonl")).unwrap();
    assert_eq!(lines(&shards[0]).lines().count(), 4);
    assert!(lines(&shards[1]).starts_with("{\"index\":4,"));

    let merged = root.join("merged");
    let args = |out: &Path, dirs: &[&PathBuf]| {
        let mut c = ffpick(&["campaign", "merge", "--out"]);
        c.arg(out).args(dirs);
        c
    };
    // Any order.
    let text = ok(args(&merged, &[&shards[2], &shards[0], &shards[1]])
        .output()
        .unwrap());
    assert!(text.contains("3 shards merged"), "{text}");
    assert_eq!(lines(&merged), lines(&whole));
    assert_eq!(summary(&merged), summary(&whole));
    let manifest = |d: &Path| {
        let t = std::fs::read_to_string(d.join("manifest.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
        for k in ["created_unix_s", "created_utc"] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(manifest(&merged), manifest(&whole));
    ok(ffpick(&["replay"]).arg(&merged).output().unwrap());

    // Overlap, gap, a finished record in the way, a whole campaign, a foreign shard.
    let err = refused(
        args(&root.join("m2"), &[&shards[0], &shards[0], &shards[1]])
            .output()
            .unwrap(),
    );
    assert!(err.contains("are both shard 0/3: they overlap"), "{err}");
    let err = refused(
        args(&root.join("m3"), &[&shards[0], &shards[2]])
            .output()
            .unwrap(),
    );
    assert!(err.contains("shard(s) 1/3 missing"), "{err}");
    let err = refused(
        args(&merged, &shards.iter().collect::<Vec<_>>())
            .output()
            .unwrap(),
    );
    assert!(err.contains("already holds a record"), "{err}");
    let err = refused(
        args(&root.join("m4"), &[&whole, &shards[1]])
            .output()
            .unwrap(),
    );
    assert!(err.contains("is a whole campaign, not a shard"), "{err}");
    let foreign = root.join("foreign");
    ok(
        campaign(&foreign, &["--shard", "1/3", "--set", "control.kz=0.01"])
            .output()
            .unwrap(),
    );
    let err = refused(
        args(&root.join("m5"), &[&shards[0], &foreign, &shards[2]])
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("shards of different campaigns: their profile hash differs"),
        "{err}"
    );
}

#[test]
fn a_bad_shard_is_refused_before_anything_runs() {
    let root = fresh_dir("shard-bad");
    let out = root.join("r");
    let err = refused(campaign(&out, &["--shard", "3/3"]).output().unwrap());
    assert!(err.contains("K must be below N"), "{err}");
    assert!(!out.join("tasks.jsonl").exists());
}
