//! Property tests over every parser of outside input: b-CAP packets (both directions), TK-01
//! lines, profiles and `--set` assignments, model files, dataset CSVs and manifests, campaign
//! records. Each must return (no panic, no hang), allocate at most a bound per call, and fail
//! with a message when it fails.
//! Cases are few and bounded so CI stays fast; the seeds are proptest's (failures are persisted
//! to `proptest-regressions/`).

use ffpick::hw::bcap::codec::{MAX_PACKET_LEN, Packet, Variant};
use ffpick::hw::bcap::wire::read_packet;
use ffpick::hw::bcap::{BcapClient, Func};
use ffpick::hw::tk01::{LineFramer, MAX_LINE, parse_frame};
use ffpick::profile::Profile;
use ffpick::sensor::Tk01;
use ffpick::trace::Trace;
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// Counts this thread's live heap bytes and their peak, so one parse's allocation can be bounded
/// while other tests run on other threads.
struct Counting;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let _ = LIVE.try_with(|c| {
                let v = c.get() + l.size();
                c.set(v);
                let _ = PEAK.try_with(|pk| pk.set(pk.get().max(v)));
            });
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        let _ = LIVE.try_with(|c| c.set(c.get().saturating_sub(l.size())));
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak bytes allocated on this thread above the level at the call, while `f` runs.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.with(|c| c.get());
    PEAK.with(|p| p.set(base));
    let r = f();
    (r, PEAK.with(|p| p.get()).saturating_sub(base))
}

/// No parser may allocate more than this for an input of `len` bytes.
fn bound(len: usize) -> usize {
    16 * len + (4 << 20)
}

fn cfg() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("properties")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A valid packet's bytes with some bytes overwritten: near-misses reach deeper than noise.
fn mutated_packet() -> impl Strategy<Value = Vec<u8>> {
    let args = prop::collection::vec(
        prop_oneof![
            any::<i32>().prop_map(Variant::I4),
            any::<f64>().prop_map(Variant::R8),
            "[a-zA-Z ]{0,20}".prop_map(|s| Variant::bstr(&s)),
            prop::collection::vec(any::<f64>(), 0..8).prop_map(Variant::R8Array),
        ],
        0..4,
    );
    (
        any::<u16>(),
        any::<i32>(),
        args,
        prop::collection::vec((any::<usize>(), any::<u8>()), 0..6),
    )
        .prop_map(|(serial, id, args, edits)| {
            let mut b = Packet::new(serial, id, args).encode();
            let n = b.len();
            for (at, v) in edits {
                b[at % n] = v;
            }
            b
        })
}

proptest! {
    #![proptest_config(cfg())]

    #[test]
    fn bcap_decode_never_panics_and_round_trips(bytes in prop_oneof![
        prop::collection::vec(any::<u8>(), 0..256),
        mutated_packet(),
    ]) {
        let (r, peak) = peak_of(|| Packet::decode(&bytes));
        prop_assert!(peak <= bound(bytes.len()), "{peak} bytes for {}", bytes.len());
        match r {
            Ok(p) => prop_assert_eq!(Packet::decode(&p.encode()).unwrap(), p),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// The client's direction: whatever a server sends, reading stops with a packet or an error,
    /// never allocating from a length it has not checked.
    #[test]
    fn bcap_stream_reading_is_bounded(bytes in prop_oneof![
        prop::collection::vec(any::<u8>(), 0..256),
        mutated_packet(),
        any::<u32>().prop_map(|len| {
            let mut b = vec![0x01];
            b.extend_from_slice(&len.to_le_bytes());
            b
        }),
    ]) {
        let mut cur = std::io::Cursor::new(bytes.clone());
        let (r, peak) = peak_of(|| read_packet(&mut cur));
        prop_assert!(peak <= bound(bytes.len().min(MAX_PACKET_LEN)), "{peak}");
        if let Err(e) = r {
            prop_assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn tk01_lines_parse_or_fail_cleanly(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        let p = Profile::load(root().join("profiles/m6-sim.toml")).unwrap();
        let tk = Tk01::new(p.sensor());
        let mut f = LineFramer::new();
        let mut lines = Vec::new();
        let ((), peak) = peak_of(|| f.push(&bytes, |l| lines.push(l)));
        prop_assert!(peak <= bound(MAX_LINE) , "{peak}");
        let _ = parse_frame(&bytes, &tk);
        for l in lines {
            if let ffpick::hw::tk01::Line::Frame(b) = l {
                prop_assert!(b.len() <= MAX_LINE);
                if let Ok(r) = parse_frame(&b, &tk) {
                    prop_assert!(r.t1.is_finite() && r.t2.is_finite() && r.d.is_finite());
                }
            }
        }
    }

    /// A shipped profile with one line replaced by junk: an error names the file, or it loads.
    #[test]
    fn profiles_fail_with_one_line_naming_the_file(
        line in 0usize..140,
        junk in prop_oneof![
            "[a-z_]{1,12} = [-0-9.e]{1,12}",
            "[a-z_]{1,12} = \\[[-0-9., ]{0,30}\\]",
            "[ -~]{0,40}",
            Just("watchdog_ms = nan".to_string()),
            Just("workspace_max_mm = [inf, 1e300, -0.0]".to_string()),
        ],
    ) {
        let text = std::fs::read_to_string(root().join("profiles/m6-cobotta.toml")).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        let at = line % lines.len();
        lines[at] = &junk;
        let edited = lines.join("\n");
        let (r, peak) = peak_of(|| Profile::from_toml(&edited, "fuzz.toml"));
        prop_assert!(peak <= bound(edited.len()), "{peak}");
        if let Err(e) = r {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("fuzz.toml"), "{}", msg);
            prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
        }
    }

    /// A `--set` assignment of any shape on a shipped profile: it applies, or fails in one line
    /// naming the assignment (or, for a value out of range, the file and key).
    #[test]
    fn set_assignments_apply_or_fail_in_one_line(
        assignment in prop_oneof![
            "(grasp|control|finger|rig\\.sim|sensor)\\.[a-z_]{1,16} ?= ?[-0-9.e]{1,12}",
            "[a-z_.]{0,20}=\\[[-0-9., ]{0,30}\\]?",
            "[ -~]{0,60}",
            Just("control.kx=nan".to_string()),
            Just("rig.sim.bolts=99999999999999999999".to_string()),
        ],
    ) {
        let m6 = Profile::load(root().join("profiles/m6-sim.toml")).unwrap();
        let one = [assignment];
        let (r, peak) = peak_of(|| m6.with_set(&one));
        prop_assert!(peak <= 4 * 1024 * 1024, "{peak}");
        if let Err(e) = r {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("--set ") || msg.contains("m6-sim.toml"), "{}", msg);
            prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
        }
    }

    /// The shipped model with one number replaced: it loads or fails naming the file.
    #[test]
    fn model_files_are_bounded_before_allocation(
        nth in 0usize..200,
        value in prop_oneof![
            any::<u64>().prop_map(|v| v.to_string()),
            any::<f64>().prop_map(|v| format!("{v:e}")),
            Just("-1".to_string()),
            Just("1e400".to_string()),
        ],
    ) {
        let text = std::fs::read_to_string(root().join("recordings/models/m6-sim.model.json"))
            .unwrap();
        // Replace the nth number-looking token.
        let mut out = String::new();
        let mut k = 0;
        let mut chars = text.char_indices().peekable();
        let mut prev_num = false;
        while let Some((_, c)) = chars.next() {
            let num = c.is_ascii_digit();
            if num && !prev_num {
                if k == nth {
                    out.push_str(&value);
                    while chars.peek().is_some_and(|(_, c)| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-') {
                        chars.next();
                    }
                    k += 1;
                    prev_num = true;
                    continue;
                }
                k += 1;
            }
            prev_num = num;
            out.push(c);
        }
        let path = tmp("models").join(format!("m{nth}.json"));
        std::fs::write(&path, &out).unwrap();
        let (r, peak) = peak_of(|| ffpick::estimate::Model::load(&path));
        prop_assert!(peak <= bound(out.len()), "{peak} bytes");
        if let Err(e) = r {
            prop_assert!(e.to_string().contains("m"), "{}", e);
        }
    }

    #[test]
    fn dataset_csvs_parse_or_fail_cleanly(text in prop_oneof![
        "[ -~\n]{0,400}",
        prop::collection::vec((any::<f64>(), any::<f64>()), 0..20).prop_map(|rows| {
            let mut s = String::from("t_s,t11,t12,t21,t22,d1,d2\n");
            for (i, (a, b)) in rows.iter().enumerate() {
                s += &format!("{},{a},{b},0,0,0.3,0.3\n", i as f64 * 0.005);
            }
            s
        }),
    ]) {
        let (r, peak) = peak_of(|| Trace::from_csv(&text));
        prop_assert!(peak <= bound(text.len()), "{peak}");
        match r {
            Ok(t) => prop_assert!(t.rows.iter().flatten().all(|v| v.is_finite())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn dataset_manifests_open_or_fail_cleanly(lines in prop::collection::vec(prop_oneof![
        "[ -~]{0,80}",
        "(\\.\\./){0,4}[a-z/.]{0,20}".prop_map(|f| format!("{{\"file\":{f:?},\"count\":0}}")),
    ], 0..12), case in any::<u32>()) {
        let root = tmp("manifests").join(case.to_string());
        let ds = root.join("ds");
        std::fs::create_dir_all(&ds).unwrap();
        std::fs::write(ds.join("manifest.jsonl"), lines.join("\n")).unwrap();
        let (r, peak) = peak_of(|| {
            ffpick::dataset::Dataset::open(&root, "ds").and_then(|d| d.load().map(|x| (d, x)))
        });
        prop_assert!(peak <= bound(4096), "{peak}");
        if let Ok((d, _)) = r {
            for m in d.entries() {
                prop_assert!(ffpick::dataset::plain_file_name(&m.file), "{}", m.file);
            }
        }
    }
}

/// Records: a real record's task file cut at any byte or with a byte flipped opens or fails
/// with a message; it never panics.
#[test]
fn campaign_records_open_or_fail_cleanly() {
    let src = make_record(&tmp("record-src"));
    let rec = ffpick::records::open(&src).unwrap();
    let tasks = std::fs::read(src.join(ffpick::records::TASKS_FILE)).unwrap();
    assert!(!rec.tasks.is_empty());
    let mut runner = proptest::test_runner::TestRunner::new(cfg());
    runner
        .run(
            &(0..tasks.len(), any::<u8>(), any::<bool>()),
            |(at, byte, cut)| {
                let mut t = tasks.clone();
                if cut {
                    t.truncate(at);
                } else {
                    t[at] = byte;
                }
                std::fs::write(src.join(ffpick::records::TASKS_FILE), &t).unwrap();
                let (r, peak) = peak_of(|| ffpick::records::open(&src));
                // The profile and manifest beside the tasks are read too.
                prop_assert!(peak <= bound(t.len() + (64 << 10)), "{}", peak);
                match r {
                    Ok(r) => prop_assert!(r.tasks.len() <= rec.tasks.len()),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
                Ok(())
            },
        )
        .unwrap();
}

/// A record of a 2-task campaign on the simulated rig (the CLI, once).
fn make_record(dir: &Path) -> PathBuf {
    let out = dir.join("rec");
    let _ = std::fs::remove_dir_all(&out);
    let p = Profile::load(root().join("profiles/m6-sim.toml"))
        .unwrap()
        .edited(|r| {
            if let Some(s) = r.rig.sim.as_mut() {
                s.bolts = 8;
            }
            r.campaign.max_attempts = 1;
        })
        .unwrap();
    let prof = dir.join("p.toml");
    std::fs::write(&prof, p.to_toml()).unwrap();
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args(["campaign", "--trials", "2", "--no-estimation", "--profile"])
        .arg(&prof)
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    out
}

/// The server's direction: arbitrary (well-framed) calls to the virtual COBOTTA each get an
/// answer, and it keeps serving.
#[test]
fn the_virtual_cobotta_answers_any_call() {
    let p = Profile::load(root().join("profiles/m6-cobotta.toml")).unwrap();
    let server = ffpick::hw::virtual_cobotta::VirtualCobotta::start(
        std::net::TcpListener::bind("127.0.0.1:0").unwrap(),
        ffpick::rigs::open_backing(&p, ffpick::rigs::Backing::Kinematic).unwrap(),
        p.period_s(),
        Default::default(),
    )
    .unwrap();
    let addr = server.addr().to_string();
    let mut runner = proptest::test_runner::TestRunner::new(cfg());
    let funcs: Vec<i32> = Func::ALL.iter().map(|f| f.id()).chain([0, 999]).collect();
    runner
        .run(
            &(
                prop::sample::select(funcs),
                prop::collection::vec(
                    prop_oneof![
                        any::<i32>().prop_map(Variant::I4),
                        any::<f64>().prop_map(Variant::R8),
                        "[a-zA-Z@P(),.0-9 -]{0,30}".prop_map(|s| Variant::bstr(&s)),
                        prop::collection::vec(any::<f64>(), 0..8).prop_map(Variant::R8Array),
                    ],
                    0..4,
                ),
            ),
            |(id, args)| {
                let mut c = BcapClient::connect(&addr, std::time::Duration::from_secs(2))
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                let func = Func::from_id(id).unwrap_or(Func::ServiceStart);
                // Raw id through the wire: unknown ids included.
                let r = if Func::from_id(id).is_some() {
                    c.call(func, "", args)
                } else {
                    c.call(Func::RobotExecute, "", vec![Variant::I4(id)])
                };
                if let Err(e) = r {
                    prop_assert!(!e.link_dead(), "{}", e);
                }
                Ok(())
            },
        )
        .unwrap();
    // Still serving.
    let mut c = BcapClient::connect(&addr, std::time::Duration::from_secs(2)).unwrap();
    c.call(Func::ServiceStart, "", vec![Variant::bstr("")])
        .unwrap();
}
