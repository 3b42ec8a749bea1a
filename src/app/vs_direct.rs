//! The same tasks two ways: directly on the simulation, and through the virtual COBOTTA (b-CAP
//! slave mode, TK-01 over pseudo-terminals, the same physics) scored from its truth channel —
//! so what the real interfaces cost shows task by task. Both runs are campaign records under
//! one folder (`direct/`, `cobotta/`); the COBOTTA one is marked `scored_from`.
//!
//! A rig fault on the COBOTTA path (a watchdog trip on a loaded host) does not end the
//! comparison: the rig is reconnected and the campaign resumed, the task in flight run again
//! from its seed (its world restarts), and the faults are counted.

use super::AppError;
use crate::campaign::{CampaignControl, CampaignError, RigFactory, RigFactoryError, TaskRecord};
use crate::counting::CountEstimator;
use crate::hw::CobottaRig;
use crate::hw::virtual_cobotta::truth::{HandStays, SCORED_FROM, TruthScored};
use crate::hw::virtual_cobotta::{self, Lateness, VirtualCobotta};
use crate::profile::Profile;
use crate::records::{self, Manifest, Record, RecordError, Start};
use crate::rig::Rig;
use crate::rigs::OpenRigError;
use crate::safety::{Guarded, Limits};
use crate::sim::SimRig;
use std::fmt::Write as _;
use std::net::TcpListener;
use std::path::{Path, PathBuf};

/// Faults on the COBOTTA path after which the comparison gives up.
pub const MAX_FAULTS: u32 = 10;

#[derive(Debug, Clone)]
pub struct Options {
    /// The virtual COBOTTA's time scale (1: real time, what the client's 8 ms cycle expects).
    pub speed: f64,
    /// The client's sensor watchdog, ms (`None`: the profile's); the slack a loaded host needs.
    pub watchdog_ms: Option<f64>,
    /// The folder of both records.
    pub out: PathBuf,
}

/// Which run a task belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Direct,
    Cobotta,
}

pub struct VsDirect {
    pub direct: Record,
    pub cobotta: Record,
    /// Rig faults on the COBOTTA path (each resumed), with their reasons.
    pub faults: Vec<String>,
    /// How far the virtual COBOTTA's world fell behind real time.
    pub lateness: Lateness,
}

/// Run `profile`'s campaign (its trials, seed, condition) directly, then through a virtual
/// COBOTTA started here on loopback.
pub fn vs_direct(
    profile: &Profile,
    estimator: Option<&dyn CountEstimator>,
    opts: &Options,
    on_task: &mut dyn FnMut(Side, &TaskRecord),
) -> Result<VsDirect, AppError> {
    let control = CampaignControl::new();
    let direct_dir = opts.out.join("direct");
    let sim_factory = {
        let p = profile.clone();
        move || -> Result<Box<dyn Rig>, RigFactoryError> {
            Ok(Box::new(crate::rigs::open_sim(&p)?))
        }
    };
    let manifest = Manifest::new(
        profile,
        estimator.map(|e| e.model_hash()),
        sim_describe(profile),
    );
    records::run_campaign(
        &direct_dir,
        Start::New { profile, manifest },
        estimator,
        &sim_factory,
        1,
        &control,
        &mut |t| on_task(Side::Direct, t),
        &|_, _| {},
    )?;
    let direct = records::open(&direct_dir)?;
    let (cobotta, faults, lateness) = through_cobotta(profile, estimator, opts, on_task)?;
    Ok(VsDirect {
        direct,
        cobotta,
        faults,
        lateness,
    })
}

fn sim_describe(profile: &Profile) -> String {
    SimRig::new(profile)
        .map(|r| crate::rig::Rig::describe(&r))
        .unwrap_or_else(|_| "sim".into())
}

fn through_cobotta(
    profile: &Profile,
    estimator: Option<&dyn CountEstimator>,
    opts: &Options,
    on_task: &mut dyn FnMut(Side, &TaskRecord),
) -> Result<(Record, Vec<String>, Lateness), AppError> {
    let sim = SimRig::new(profile).map_err(|source| OpenRigError::Sim {
        file: profile.source.display().to_string(),
        source,
    })?;
    let backing = Box::new(Guarded::new(HandStays(sim), profile));
    let listener =
        TcpListener::bind("127.0.0.1:0").map_err(|e| AppError::io(Path::new("127.0.0.1:0"), e))?;
    let server = VirtualCobotta::start(
        listener,
        backing,
        profile.period_s(),
        virtual_cobotta::Options {
            speed: opts.speed,
            ..virtual_cobotta::Options::default()
        },
    )
    .map_err(|source| OpenRigError::Cobotta {
        file: profile.source.display().to_string(),
        source,
    })?;
    let client = point_at(profile, &server)?;
    let watchdog_ms = opts.watchdog_ms.unwrap_or(profile.safety().watchdog_ms);
    let truth = server.truth_channel();
    let factory = move || -> Result<Box<dyn Rig>, RigFactoryError> {
        let rig = CobottaRig::connect_with(&client, watchdog_ms).map_err(|source| {
            OpenRigError::Cobotta {
                file: client.source.display().to_string(),
                source,
            }
        })?;
        let _ = crate::hw::realtime::raise_current_thread("pipeline");
        let lim = Limits {
            watchdog_ms,
            ..Limits::from_profile(&client)
        };
        Ok(Box::new(TruthScored {
            inner: Guarded::with_limits(rig, lim),
            truth: truth.clone(),
        }))
    };
    let dir = opts.out.join("cobotta");
    let mut manifest = Manifest::new(
        profile,
        estimator.map(|e| e.model_hash()),
        format!(
            "virtual COBOTTA {} (speed {}, client watchdog {watchdog_ms} ms)",
            server.addr(),
            opts.speed
        ),
    );
    manifest.scored_from = Some(SCORED_FROM.to_string());
    let faults = run_resuming(&dir, profile, manifest, estimator, &factory, on_task)?;
    let lateness = server.lateness();
    drop(server);
    Ok((records::open(&dir)?, faults, lateness))
}

/// The profile pointed at the virtual COBOTTA (its b-CAP address and its two ptys).
fn point_at(profile: &Profile, server: &VirtualCobotta) -> Result<Profile, AppError> {
    let addr = server.addr().to_string();
    let ports = server.pty_paths().clone();
    Ok(profile.edited(|raw| {
        if let Some(c) = raw.rig.cobotta.as_mut() {
            c.bcap_addr = addr;
            c.sensor_ports = [
                ports[0].display().to_string(),
                ports[1].display().to_string(),
            ];
        }
    })?)
}

/// Run the campaign into `dir`; on a rig fault reconnect and resume (at most [`MAX_FAULTS`]).
fn run_resuming(
    dir: &Path,
    profile: &Profile,
    manifest: Manifest,
    estimator: Option<&dyn CountEstimator>,
    factory: &RigFactory<'_>,
    on_task: &mut dyn FnMut(Side, &TaskRecord),
) -> Result<Vec<String>, AppError> {
    let mut faults = Vec::new();
    let mut start = Start::New { profile, manifest };
    loop {
        let control = CampaignControl::new();
        let r = records::run_campaign(
            dir,
            start,
            estimator,
            factory,
            1,
            &control,
            &mut |t| on_task(Side::Cobotta, t),
            &|_, _| {},
        );
        match r {
            Ok(_) => return Ok(faults),
            Err(RecordError::Campaign(CampaignError::RigFault(f)))
                if faults.len() < MAX_FAULTS as usize =>
            {
                tracing::warn!("vs-direct: {f}; reconnecting and resuming");
                faults.push(f.to_string());
            }
            Err(e) => return Err(e.into()),
        }
        start = Start::Resume;
    }
}

/// Both runs task by task, then both Table II rows and their differences.
pub fn compare_text(v: &VsDirect, title: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "task  direct: end              placed  time s  att  | cobotta: end             placed  time s  att"
    );
    let n = v.direct.tasks.len().max(v.cobotta.tasks.len());
    let cell = |t: Option<&TaskRecord>| match t {
        None => format!("{:<16} {:>6}  {:>6}  {:>3}", "-", "-", "-", "-"),
        Some(t) => format!(
            "{:<16} {:>6}  {:>6.1}  {:>3}",
            super::campaign::end_name(&t.outcome.end),
            t.outcome
                .placed_true
                .map_or("?".to_string(), |n| n.to_string()),
            t.outcome.time_s,
            t.outcome.attempts.len()
        ),
    };
    for i in 0..n {
        let _ = writeln!(
            out,
            "{:>4}  {}  | {}",
            i + 1,
            cell(v.direct.tasks.get(i)),
            cell(v.cobotta.tasks.get(i))
        );
    }
    let (d, c) = (v.direct.summary(), v.cobotta.summary());
    out.push_str(&d.to_text(&format!("{title} — directly on the simulation")));
    out.push_str(&c.to_text(&format!(
        "{title} — through the virtual COBOTTA (scored from {SCORED_FROM})"
    )));
    let pts = match (d.success_rate, c.success_rate) {
        (Some(a), Some(b)) => format!("{:+.1} points", (b - a) * 100.0),
        _ => "-".into(),
    };
    let _ = writeln!(
        out,
        "cobotta − direct: success {pts}, mean task time {:+.2} s",
        c.mean_task_time_s - d.mean_task_time_s
    );
    let _ = writeln!(
        out,
        "cobotta path: {} rig faults (each reconnected and resumed){}",
        v.faults.len(),
        v.faults
            .iter()
            .map(|f| format!("\n  {f}"))
            .collect::<String>()
    );
    let _ = writeln!(out, "virtual COBOTTA lateness: {}", v.lateness);
    // The COBOTTA path's task times are host time (frame arrivals): time the virtual world gave
    // up (it ran slower than real time) is in them, and is no cost of the interfaces.
    if !v.cobotta.tasks.is_empty() {
        let n = v.cobotta.tasks.len() as f64;
        let given_up_s = v.lateness.behind_ms / 1e3 / n;
        let _ = writeln!(
            out,
            "cobotta mean task time less the world's lateness: {:.2} s ({:+.2} s against direct)",
            c.mean_task_time_s - given_up_s,
            c.mean_task_time_s - given_up_s - d.mean_task_time_s
        );
    }
    out
}
