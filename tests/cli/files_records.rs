//! Records that refuse tampering and reports that survive any finite value: a resume of a record
//! whose stored profile was edited, `--out` into a folder with someone else's `manifest.json`,
//! `report --svg` aimed at the record's own files, task times of 1e300 and 1e15 s, a dataset
//! whose manifest lists a sample twice, and a campaign manifest re-serialised with the same
//! content.

use crate::files_util::*;
use std::path::Path;

fn edit_profile(rec: &Path, from: &str, to: &str) {
    let path = rec.join("profile.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{from}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn a_resume_of_an_edited_record_is_refused_naming_what_differs() {
    let root = workspace("files-tampered-resume");
    let rec = record(&root, "2");
    let tasks = std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap();
    let first = format!("{}\n", tasks.lines().next().unwrap());
    let cases = [
        (
            "trials = 2",
            "trials = 9",
            "campaign.trials = 9, the manifest's 2",
        ),
        (
            "seed = 3",
            "seed = 4",
            "campaign.seed = 4, the manifest's 3",
        ),
        ("bolts = 12", "bolts = 20", "its hash is"),
    ];
    let original = std::fs::read_to_string(rec.join("profile.toml")).unwrap();
    for (from, to, want) in cases {
        std::fs::write(rec.join("profile.toml"), &original).unwrap();
        std::fs::write(rec.join("tasks.jsonl"), &first).unwrap();
        edit_profile(&rec, from, to);
        let o = ffpick_in(&root, &["campaign", "--resume", "R"]);
        let e = text(&o.stderr);
        assert!(!o.status.success(), "{to}: resumed: {e}");
        assert!(e.contains("not resuming") && e.contains(want), "{to}: {e}");
        assert!(e.contains("profile.toml"), "{e}");
        // Nothing was appended.
        assert_eq!(
            std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap(),
            first
        );
    }
    // Untouched, it resumes to the same bytes as the uninterrupted run.
    std::fs::write(rec.join("profile.toml"), &original).unwrap();
    let o = ffpick_in(&root, &["campaign", "--resume", "R"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap(),
        tasks
    );
}

#[test]
fn out_into_a_folder_with_an_unrelated_manifest_is_refused() {
    let root = workspace("files-out-unrelated");
    std::fs::create_dir_all(root.join("X")).unwrap();
    let theirs = "{\"name\": \"someone else's\"}\n";
    std::fs::write(root.join("X/manifest.json"), theirs).unwrap();
    let o = ffpick_in(
        &root,
        &[
            "campaign",
            "--profile",
            "p.toml",
            "--trials",
            "1",
            "--no-estimation",
            "--out",
            "X",
        ],
    );
    let e = text(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("not a campaign record's; not overwriting it"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_to_string(root.join("X/manifest.json")).unwrap(),
        theirs
    );
    // A finished record is not started over either.
    record(&root, "1");
    let o = ffpick_in(
        &root,
        &[
            "campaign",
            "--profile",
            "p.toml",
            "--trials",
            "1",
            "--out",
            "R",
        ],
    );
    assert!(text(&o.stderr).contains("already holds a campaign; use --resume"));
}

#[test]
fn report_svg_never_overwrites_the_record_and_draws_any_finite_time() {
    let root = workspace("files-report-svg");
    let rec = record(&root, "2");
    let tasks = std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap();
    for own in ["R/tasks.jsonl", "R/manifest.json", "R/profile.toml"] {
        let before = std::fs::read(root.join(own)).unwrap();
        let o = ffpick_in(&root, &["report", "R", "--svg", own]);
        assert!(!o.status.success(), "{own} overwritten");
        assert!(
            text(&o.stderr).contains("not overwriting it"),
            "{}",
            text(&o.stderr)
        );
        assert_eq!(std::fs::read(root.join(own)).unwrap(), before);
    }
    for time in ["1e300", "1e15", "1.7976931348623157e308"] {
        let mut lines: Vec<serde_json::Value> = tasks
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        lines[0]["time_s"] = serde_json::Value::from(time.parse::<f64>().unwrap());
        let text_out: String = lines.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(rec.join("tasks.jsonl"), text_out).unwrap();
        let o = ffpick_in(&root, &["report", "R", "--svg", "R/report.svg"]);
        assert!(o.status.success(), "{time}: {}", text(&o.stderr));
        let svg = std::fs::read_to_string(rec.join("report.svg")).unwrap();
        assert!(
            svg.ends_with("</svg>\n") && svg.len() < 1 << 20,
            "{time}: {} bytes",
            svg.len()
        );
    }
}

#[test]
fn a_sample_listed_twice_is_refused_for_training() {
    let root = workspace("files-duplicate-line");
    let o = ffpick_in(
        &root,
        &[
            "capture",
            "--profile",
            "p.toml",
            "--samples",
            "2",
            "--count",
            "0",
            "--dataset",
            "D",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let path = root.join("recordings/datasets/D/manifest.jsonl");
    let text_m = std::fs::read_to_string(&path).unwrap();
    let first = text_m.lines().next().unwrap();
    std::fs::write(&path, format!("{text_m}{first}\n")).unwrap();
    let o = ffpick_in(
        &root,
        &[
            "train",
            "--profile",
            "p.toml",
            "--dataset",
            "D",
            "--out",
            "o.json",
        ],
    );
    let e = text(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("line 3") && e.contains("is listed again (first on line 1)"),
        "{e}"
    );
    assert!(!root.join("o.json").exists());
}

#[test]
fn a_re_serialised_campaign_manifest_is_the_same_campaign() {
    let root = workspace("files-canonical-key");
    let rec = record(&root, "2");
    let add = ["dataset", "add", "--from-campaign", "R", "--dataset", "D"];
    assert!(ffpick_in(&root, &add).status.success());
    let n = manifest_files(&root, "D").len();
    assert!(n > 0);
    // Same content, other bytes: compact instead of pretty.
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rec.join("manifest.json")).unwrap()).unwrap();
    std::fs::write(rec.join("manifest.json"), m.to_string()).unwrap();
    let o = ffpick_in(&root, &add);
    assert!(
        text(&o.stdout).contains(&format!("added 0 picked samples from R ({n} already there")),
        "{}",
        text(&o.stdout)
    );
    assert_eq!(manifest_files(&root, "D").len(), n);
}

#[test]
fn the_tui_without_a_terminal_says_it_needs_one() {
    let root = workspace("files-tui-no-terminal");
    let o = ffpick_in(&root, &["tui", "--profile", "p.toml"]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("the TUI needs a terminal"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn a_trace_with_a_nan_names_the_value_not_the_count() {
    let root = workspace("files-nan-trace");
    let rec = record(&root, "2");
    let trace = std::fs::read_dir(rec.join("traces"))
        .unwrap()
        .flatten()
        .next()
        .unwrap()
        .path();
    let text_t = std::fs::read_to_string(&trace).unwrap();
    let mut lines: Vec<String> = text_t.lines().map(str::to_string).collect();
    let row = lines
        .iter()
        .position(|l| !l.starts_with('#') && !l.starts_with('t'))
        .unwrap();
    let mut cells: Vec<&str> = lines[row].split(',').collect();
    cells[2] = "NaN";
    lines[row] = cells.join(",");
    std::fs::write(root.join("nan.csv"), lines.join("\n") + "\n").unwrap();
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/recordings/models/m6-sim.model.json"
    );
    let o = ffpick_in(&root, &["estimate", "--model", model, "--trace", "nan.csv"]);
    let e = text(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(e.contains("value 3 is NaN, not a finite number"), "{e}");
}

/// The record as a real rig would have left it: no ground truth in the tasks or the traces.
fn without_truth(rec: &Path) {
    let tasks = std::fs::read_to_string(rec.join("tasks.jsonl")).unwrap();
    let mut out = String::new();
    for l in tasks.lines() {
        let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
        for a in v["attempts"].as_array_mut().unwrap() {
            a["true_held"] = serde_json::Value::Null;
        }
        out.push_str(&format!("{v}\n"));
    }
    std::fs::write(rec.join("tasks.jsonl"), out).unwrap();
    for e in std::fs::read_dir(rec.join("traces")).unwrap().flatten() {
        let t = std::fs::read_to_string(e.path()).unwrap();
        let t: String = t
            .lines()
            .map(|l| {
                if l.starts_with("# true_held:") {
                    "# true_held: -"
                } else {
                    l
                }
            })
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(e.path(), t).unwrap();
    }
}

#[test]
fn a_label_corrected_after_an_add_is_reported_not_ignored() {
    let root = workspace("files-relabelled");
    let rec = record(&root, "2");
    without_truth(&rec);
    let mut first = None;
    for e in std::fs::read_dir(rec.join("traces")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        // Repeated move-and-stops (`…r.csv`) share their attempt's label.
        let Some(ta) = name.strip_prefix('t').and_then(|n| n.strip_suffix(".csv")) else {
            continue;
        };
        if ta.ends_with('r') {
            continue;
        }
        let (task, attempt) = ta.split_once("-a").unwrap();
        let (task, attempt) = (
            task.trim_start_matches('0').to_string(),
            attempt.to_string(),
        );
        let task = if task.is_empty() {
            "0".to_string()
        } else {
            task
        };
        let label = |count: &str| {
            let o = ffpick_in(
                &root,
                &[
                    "dataset",
                    "label",
                    "--from-campaign",
                    "R",
                    "--task",
                    &task,
                    "--attempt",
                    &attempt,
                    "--count",
                    count,
                ],
            );
            assert!(o.status.success(), "{}", text(&o.stderr));
        };
        label("1");
        first.get_or_insert((task, attempt));
    }
    let add = ["dataset", "add", "--from-campaign", "R", "--dataset", "D"];
    let o = ffpick_in(&root, &add);
    assert!(
        o.status.success() && !text(&o.stderr).contains("note:"),
        "{}",
        text(&o.stderr)
    );
    let (task, attempt) = first.unwrap();
    let o = ffpick_in(
        &root,
        &[
            "dataset",
            "label",
            "--from-campaign",
            "R",
            "--task",
            &task,
            "--attempt",
            &attempt,
            "--count",
            "0",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = ffpick_in(&root, &add);
    let e = text(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("note: 1 samples already in the dataset carry another count"),
        "{e}"
    );
}

#[test]
fn the_next_capture_moves_orphans_aside_and_removes_leftover_tmp_files() {
    let root = workspace("files-orphans");
    let capture = [
        "capture",
        "--profile",
        "p.toml",
        "--samples",
        "1",
        "--count",
        "0",
        "--dataset",
        "D",
    ];
    assert!(ffpick_in(&root, &capture).status.success());
    let ds = root.join("recordings/datasets/D");
    let first = manifest_files(&root, "D")[0].clone();
    // What kill -9 between the two writes leaves: a sample never listed, a half-written temp.
    std::fs::copy(ds.join(&first), ds.join("0009-c0.csv")).unwrap();
    std::fs::write(
        ds.join(".0010-c0.csv.tmp"),
        "# ffpick dataset sample\n# cou",
    )
    .unwrap();
    let o = ffpick_in(&root, &capture);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(ds.join("discarded/0009-c0.csv").is_file());
    assert!(!ds.join(".0010-c0.csv.tmp").exists());
    let listed = manifest_files(&root, "D");
    assert_eq!(listed.len(), 2);
    assert_eq!(sample_files(&root, "D"), listed);
    // Numbers are never reused, so the orphan's name stays unique.
    assert!(listed[1].as_str() > "0009", "{listed:?}");
}
