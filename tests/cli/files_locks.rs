//! One writer at a time on a dataset and on a campaign record, through the binary as separate
//! processes: two at once lose nothing and corrupt nothing, and the one that has to give way is
//! told who holds the lock. Each race is run for real (the order is up to the scheduler) and then
//! once with the lock held by this test, so the refusal is seen every time.

use crate::files_util::*;
use ffpick::fsio::Lock;
use std::collections::HashSet;

const HELD: &str = "is being written by ffpick test (pid";

/// Every sample file on disk is listed once, and the manifest lists only files on disk.
fn assert_consistent(root: &std::path::Path, name: &str) -> usize {
    let listed = manifest_files(root, name);
    let unique: HashSet<&String> = listed.iter().collect();
    assert_eq!(unique.len(), listed.len(), "listed twice: {listed:?}");
    let mut sorted = listed.clone();
    sorted.sort();
    assert_eq!(sorted, sample_files(root, name), "orphans or missing files");
    listed.len()
}

#[test]
fn two_captures_into_one_dataset_lose_nothing_and_the_loser_is_told() {
    let root = workspace("files-two-captures");
    let args = [
        "capture",
        "--profile",
        "p.toml",
        "--samples",
        "3",
        "--count",
        "1",
        "--dataset",
        "D",
    ];
    let (a, b) = (spawn_in(&root, &args), spawn_in(&root, &args));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let mut saved = 0;
    for o in [&a, &b] {
        if o.status.success() {
            saved += 3;
        } else {
            let e = text(&o.stderr);
            assert!(e.contains("is being written by ffpick capture (pid"), "{e}");
        }
    }
    assert!(saved >= 3, "{}\n{}", text(&a.stderr), text(&b.stderr));
    assert_eq!(assert_consistent(&root, "D"), saved);

    let lock = Lock::try_acquire(&root.join("recordings/datasets/D"), "test").unwrap();
    let o = ffpick_in(&root, &args);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains(HELD) && e.contains("recordings/datasets/D"),
        "{e}"
    );
    drop(lock);
    assert_eq!(assert_consistent(&root, "D"), saved);
}

#[test]
fn two_dataset_adds_of_one_campaign_add_each_attempt_once() {
    let root = workspace("files-two-adds");
    let rec = record(&root, "3");
    let args = ["dataset", "add", "--from-campaign", "R", "--dataset", "D"];
    let (a, b) = (spawn_in(&root, &args), spawn_in(&root, &args));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    for o in [&a, &b] {
        let e = text(&o.stderr);
        assert!(
            o.status.success() || e.contains("is being written by ffpick dataset add (pid"),
            "{e}"
        );
    }
    let traces = std::fs::read_dir(rec.join("traces")).unwrap().count();
    assert!(traces > 0);
    assert_eq!(assert_consistent(&root, "D"), traces);
    // Again: everything is already there.
    let o = ffpick_in(&root, &args);
    assert!(
        text(&o.stdout).contains("added 0 picked samples"),
        "{}",
        text(&o.stdout)
    );

    let lock = Lock::try_acquire(&root.join("recordings/datasets/D"), "test").unwrap();
    let o = ffpick_in(&root, &args);
    assert!(
        !o.status.success() && text(&o.stderr).contains(HELD),
        "{}",
        text(&o.stderr)
    );
    drop(lock);
}

#[test]
fn two_resumes_of_one_record_leave_it_whole() {
    let root = workspace("files-two-resumes");
    let rec = record(&root, "4");
    // Cut the record back to its first task, as a stop after one task would have left it.
    let tasks = std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap();
    let full: Vec<&str> = tasks.lines().collect();
    std::fs::write(rec.join("tasks.jsonl"), format!("{}\n", full[0])).unwrap();
    let args = ["campaign", "--resume", "R"];
    let (a, b) = (spawn_in(&root, &args), spawn_in(&root, &args));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let wins = [&a, &b].iter().filter(|o| o.status.success()).count();
    assert!(wins >= 1, "{}\n{}", text(&a.stderr), text(&b.stderr));
    for o in [&a, &b].into_iter().filter(|o| !o.status.success()) {
        let e = text(&o.stderr);
        assert!(
            e.contains("is being written by ffpick campaign --resume (pid"),
            "{e}"
        );
    }
    // Same seed ⇒ the same task lines as the uninterrupted run, each once, in order.
    let after = std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap();
    assert_eq!(after.lines().collect::<Vec<_>>(), full);
    assert!(ffpick_in(&root, &["report", "R"]).status.success());

    let lock = Lock::try_acquire(&rec, "test").unwrap();
    let o = ffpick_in(&root, &args);
    assert!(
        !o.status.success() && text(&o.stderr).contains(HELD),
        "{}",
        text(&o.stderr)
    );
    drop(lock);
}

#[test]
fn two_campaigns_started_in_the_same_second_get_two_records() {
    let root = workspace("files-two-campaigns");
    let args = [
        "campaign",
        "--profile",
        "p.toml",
        "--trials",
        "1",
        "--no-estimation",
    ];
    let (a, b) = (spawn_in(&root, &args), spawn_in(&root, &args));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success(), "{}", text(&a.stderr));
    assert!(b.status.success(), "{}", text(&b.stderr));
    let dirs: Vec<_> = std::fs::read_dir(root.join("recordings/campaigns"))
        .unwrap()
        .flatten()
        .collect();
    assert_eq!(dirs.len(), 2);
    for d in dirs {
        let t = std::fs::read_to_string(d.path().join("tasks.jsonl")).unwrap();
        assert_eq!(t.lines().count(), 1, "{}", d.path().display());
    }
    // The same name claimed twice (the same second, for certain) gives two folders.
    let campaigns = root.join("claimed");
    let first = ffpick::records::claim_dir(&campaigns, "m6-est-s1-n1-20261224T150000Z");
    let second = ffpick::records::claim_dir(&campaigns, "m6-est-s1-n1-20261224T150000Z");
    assert_eq!(first.file_name().unwrap(), "m6-est-s1-n1-20261224T150000Z");
    assert_eq!(
        second.file_name().unwrap(),
        "m6-est-s1-n1-20261224T150000Z-2"
    );
}
