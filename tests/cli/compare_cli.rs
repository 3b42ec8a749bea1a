//! `ffpick compare A B` on records of the pile test rig: a record against a copy of itself (what
//! a rerun of the same seed writes) differs in nothing; the same tasks with the Eq. 3 gain halved
//! are found slower; records of other tasks are refused.

use crate::common::pile_rig::{PileRig, small_campaign};
use ffpick::campaign::{CampaignControl, RigFactoryError, TaskRecord};
use ffpick::profile::Profile;
use ffpick::records::{self, Manifest, Start};
use ffpick::rig::Rig;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("compare-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn record(dir: &Path, p: &Profile) {
    let factory = || Ok(Box::new(PileRig::new(p)) as Box<dyn Rig>);
    let factory: &(dyn Fn() -> Result<Box<dyn Rig>, RigFactoryError> + Sync) = &factory;
    records::run_campaign(
        dir,
        Start::New {
            profile: p,
            manifest: Manifest::new(p, None, "pile test rig".into()),
        },
        None,
        factory,
        2,
        &CampaignControl::new(),
        &mut |_: &TaskRecord| {},
        &|_, _| {},
    )
    .unwrap();
}

fn compare(a: &Path, b: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .arg("compare")
        .args([a, b])
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_rerun_differs_in_nothing_and_a_halved_descent_gain_is_found() {
    let p = small_campaign("m6-sim", 30, false);
    let (a, copy, slow) = (tmp("a"), tmp("a-again"), tmp("kz-half"));
    record(&a, &p);
    std::fs::create_dir_all(&copy).unwrap();
    for f in [
        records::MANIFEST_FILE,
        records::PROFILE_FILE,
        records::TASKS_FILE,
    ] {
        std::fs::copy(a.join(f), copy.join(f)).unwrap();
    }
    let same = stdout(&compare(&a, &copy));
    assert_eq!(
        same.matches("no detectable difference").count(),
        3,
        "{same}"
    );
    assert!(same.contains("30 paired tasks"), "{same}");

    let kz = p.control().kz;
    let worse = p.edited(|r| r.control.kz = kz / 2.0).unwrap();
    record(&slow, &worse);
    let text = stdout(&compare(&a, &slow));
    let time_line = text.lines().find(|l| l.contains("mean time")).unwrap();
    assert!(time_line.ends_with(": a detectable difference"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&stdout(
        &Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["compare", "--json"])
            .args([&a, &slow])
            .output()
            .unwrap(),
    ))
    .unwrap();
    assert!(json["time_s"]["diff"].as_f64().unwrap() > 0.0, "{json}");
    assert_eq!(json["tasks"], 30);
}

#[test]
fn records_of_other_tasks_are_refused_with_the_reason() {
    let p = small_campaign("m6-sim", 2, false);
    let (a, b) = (tmp("seed-a"), tmp("seed-b"));
    record(&a, &p);
    record(&b, &p.edited(|r| r.campaign.seed += 1).unwrap());
    let o = compare(&a, &b);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("are not the same tasks: campaign seeds differ"),
        "{err}"
    );
}
