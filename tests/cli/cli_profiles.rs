//! `ffpick check` through the built binary: shipped profiles pass, every bad profile fails with a
//! message naming its key (the `# expect:` line of each file); `--set` changes one value or fails
//! the same way.

use std::path::Path;
use std::process::Command;

fn check(path: &Path) -> (bool, String, String) {
    check_set(path, &[])
}

/// `ffpick check PATH --set A …`.
fn check_set(path: &Path, set: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .arg("check")
        .arg(path)
        .args(set.iter().flat_map(|a| ["--set", a]))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run ffpick");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn shipped_profiles_are_accepted() {
    for name in [
        "m6-sim",
        "m3-sim",
        "m6-cobotta",
        "m3-cobotta",
        "variants/m6-sim-rubber-bar",
        "variants/m3-sim-rubber-bar",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("profiles/{name}.toml"));
        let (ok, stdout, stderr) = check(&path);
        assert!(ok, "{name}: {stderr}");
        assert!(
            stdout.contains("[control]") && stdout.contains(": ok"),
            "{stdout}"
        );
    }
}

#[test]
fn every_bad_profile_is_rejected_naming_its_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_profiles");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be `# expect: KEY`", path.display()));
        let (ok, _, stderr) = check(&path);
        assert!(!ok, "{} was accepted", path.display());
        let file = path.file_name().unwrap().to_str().unwrap();
        assert!(
            stderr.contains(file),
            "{file}: message does not name the file: {stderr}"
        );
        assert!(
            stderr.contains(expect),
            "{file}: message does not name `{expect}`: {stderr}"
        );
        assert_eq!(
            stderr.lines().count(),
            1,
            "{file}: one clear line wanted: {stderr}"
        );
        seen += 1;
    }
    assert!(seen >= 10, "only {seen} bad profiles");
}

#[test]
fn check_notes_a_move_and_stop_longer_than_the_pick_bin() {
    // The sim's 100 mm move over its 90 mm bin, tips 10 mm along the move.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-sim.toml");
    let (ok, stdout, stderr) = check(&path);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("# note: at the ends of the move-and-stop (move_stop.distance_mm) the fingertips pass 10.0 mm beyond the walls of the pick bin (rig.bin.size_mm)"),
        "{stdout}"
    );
}

#[test]
fn missing_file_is_a_clear_error() {
    let (ok, _, stderr) = check(Path::new("profiles/nope.toml"));
    assert!(!ok && stderr.contains("profiles/nope.toml"), "{stderr}");
}

/// The rubber-bar variants say they are the shipped sim profiles with only the finger sheets and
/// the grip force changed; a change to a shipped profile that the variant misses fails here.
#[test]
fn rubber_bar_variants_differ_from_the_shipped_profiles_only_in_the_finger_and_grip() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let resolved = |rel: &str| -> toml::Table {
        let p = ffpick::profile::Profile::load(root.join(rel)).expect(rel);
        let mut t: toml::Table = p.to_toml().parse().expect("resolved TOML");
        let finger = t["finger"].as_table_mut().unwrap();
        finger.remove("bar");
        finger.remove("cross");
        t["grasp"].as_table_mut().unwrap().remove("close_force_n");
        t
    };
    for o in ["m6", "m3"] {
        assert_eq!(
            resolved(&format!("profiles/{o}-sim.toml")),
            resolved(&format!("profiles/variants/{o}-sim-rubber-bar.toml")),
            "{o}"
        );
    }
}

#[test]
fn set_changes_the_checked_profile_or_fails_in_one_line() {
    let m6 = Path::new("profiles/m6-sim.toml");
    let (_, plain, _) = check(m6);
    let (ok, set, stderr) = check_set(
        m6,
        &[
            "grasp.close_force_n=0.6",
            "rig.sim.bolts=120",
            "grasp.rule=before_move",
        ],
    );
    assert!(ok, "{stderr}");
    for line in [
        "close_force_n = 0.6",
        "bolts = 120",
        "rule = \"before_move\"",
    ] {
        assert!(set.lines().any(|l| l == line), "{line} missing:\n{set}");
        assert!(!plain.lines().any(|l| l == line), "{line} already shipped");
    }
    let hash = |out: &str| out.lines().next().unwrap_or("").to_string();
    assert_ne!(hash(&plain), hash(&set));
    for (a, says) in [
        (
            "grasp.close_forc=0.6",
            "--set grasp.close_forc=0.6: unknown field `close_forc`",
        ),
        ("control.kx=-1", "control.kx = -1.0: must be > 0"),
    ] {
        let (ok, _, stderr) = check_set(m6, &[a]);
        assert!(!ok && stderr.contains(says), "{a}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
}
