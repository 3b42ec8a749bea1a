//! Random damage to a campaign record and a dataset — a file cut short, a line repeated, swapped
//! or dropped, a byte changed — and every reader either loads something consistent or refuses
//! with a short message: never a panic, a hang, or a silent mix (task indices that skip or
//! repeat, a sample listed twice, a resume of a profile other than the manifest's).

use crate::files_util::*;
use ffpick::dataset::Dataset;
use ffpick::records;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

const FILES: [&str; 6] = [
    "R/tasks.jsonl",
    "R/manifest.json",
    "R/profile.toml",
    "R/traces/labels.jsonl",
    "recordings/datasets/D/manifest.jsonl",
    "recordings/datasets/D/0001-c1.csv",
];

#[derive(Debug, Clone)]
enum Damage {
    Truncate(usize),
    Duplicate(usize),
    Swap(usize, usize),
    Drop(usize),
    Byte(usize, u8),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        any::<usize>().prop_map(Damage::Truncate),
        any::<usize>().prop_map(Damage::Duplicate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Damage::Swap(a, b)),
        any::<usize>().prop_map(Damage::Drop),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Damage::Byte(p, b)),
    ]
}

fn apply(bytes: &[u8], d: &Damage) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = bytes
        .split_inclusive(|b| *b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    let n = lines.len().max(1);
    match *d {
        Damage::Truncate(p) => return bytes[..p % (bytes.len() + 1)].to_vec(),
        Damage::Byte(p, b) if !bytes.is_empty() => {
            let mut v = bytes.to_vec();
            v[p % bytes.len()] = b;
            return v;
        }
        Damage::Byte(..) => {}
        Damage::Duplicate(i) if !lines.is_empty() => {
            let l = lines[i % n].clone();
            lines.insert(i % n, l);
        }
        Damage::Swap(a, b) if !lines.is_empty() => lines.swap(a % n, b % n),
        Damage::Drop(i) if !lines.is_empty() => {
            lines.remove(i % n);
        }
        _ => {}
    }
    lines.concat()
}

/// A fresh copy of the template with technician labels, one file damaged.
fn damaged(case: u64, file: &str, d: &Damage) -> PathBuf {
    let root = copy_of(&format!("files-proptest-{}-{case}", std::process::id()));
    let labels = root.join("R/traces/labels.jsonl");
    std::fs::write(
        &labels,
        "{\"task\":0,\"attempt\":1,\"count\":1}\n{\"task\":1,\"attempt\":2,\"count\":0}\n",
    )
    .unwrap();
    let path = root.join(file);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, apply(&bytes, d)).unwrap();
    root
}

fn short(e: &dyn std::fmt::Display) -> bool {
    let m = e.to_string();
    !m.is_empty() && m.len() < 4000
}

fn check_record(dir: &Path) {
    match records::open(dir) {
        Ok(r) => {
            assert!(r.tasks.len() as u64 <= r.manifest.trials as u64);
            for (i, t) in r.tasks.iter().enumerate() {
                assert_eq!(t.index, i as u64, "indices skip or repeat");
            }
            assert_eq!(r.lines.len(), r.tasks.len());
        }
        Err(e) => assert!(short(&e), "{e}"),
    }
    // A resume either takes a record whose stored profile is the manifest's, or refuses.
    match records::resume(dir) {
        Ok(w) => {
            drop(w);
            let r = records::open(dir).unwrap();
            assert_eq!(r.profile.hash(), r.manifest.profile_hash);
            assert_eq!(r.profile.campaign().trials, r.manifest.trials);
            assert_eq!(r.profile.campaign().seed, r.manifest.seed);
        }
        Err(e) => assert!(short(&e), "{e}"),
    }
    match records::traces::read_labels(dir) {
        Ok(l) => assert!(l.values().all(|c| *c <= 2)),
        Err(e) => assert!(short(&e), "{e}"),
    }
}

fn check_dataset(root: &Path) {
    let ds = match Dataset::open(root.join("recordings/datasets"), "D") {
        Ok(ds) => ds,
        Err(e) => return assert!(short(&e), "{e}"),
    };
    let files: Vec<&str> = ds.entries().iter().map(|m| m.file.as_str()).collect();
    let unique: std::collections::HashSet<&&str> = files.iter().collect();
    assert_eq!(
        unique.len(),
        files.len(),
        "a sample listed twice: {files:?}"
    );
    match ds.load() {
        Ok((samples, report)) => {
            assert!(samples.len() <= files.len());
            assert!(samples.iter().all(|s| files.contains(&s.file.as_str())));
            assert!(report.skipped.iter().all(|s| short(s)));
        }
        Err(e) => assert!(short(&e), "{e}"),
    }
    match ds.load_strict() {
        Ok(samples) => assert_eq!(samples.len(), files.len()),
        Err(e) => assert!(short(&e), "{e}"),
    }
}

/// Adding the (damaged) record to the (damaged) dataset: added or refused, and afterwards no
/// sample is listed twice and every attempt of the record is in the dataset at most once.
fn check_add(root: &Path) {
    let Ok(mut ds) = Dataset::open(root.join("recordings/datasets"), "D") else {
        return;
    };
    match ffpick::dataset::add_from_campaign(&mut ds, &root.join("R")) {
        Ok(_) => {
            let ds = Dataset::open(root.join("recordings/datasets"), "D").unwrap();
            let sources: Vec<&str> = ds
                .entries()
                .iter()
                .filter_map(|m| m.labels.source.as_deref())
                .collect();
            let unique: std::collections::HashSet<&&str> = sources.iter().collect();
            assert_eq!(unique.len(), sources.len(), "an attempt added twice");
        }
        Err(e) => assert!(short(&e), "{e}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn damaged_records_and_datasets_load_consistently_or_are_refused(
        file in 0..FILES.len(),
        d in damage(),
        case in any::<u64>(),
    ) {
        let root = damaged(case, FILES[file], &d);
        check_record(&root.join("R"));
        check_dataset(&root);
        check_add(&root);
        let _ = std::fs::remove_dir_all(&root);
    }
}
