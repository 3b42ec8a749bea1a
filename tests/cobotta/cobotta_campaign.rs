//! A 3-task campaign through the cobotta profile against the virtual COBOTTA (backed by the
//! physics simulation): the campaign runner, the pipeline, the safety guard, the b-CAP session and
//! the TK-01 serial driver, all real, on loopback and pseudo-terminals. Runs in real time.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, cobotta_profile, serve};
use ffpick::campaign::{self, CampaignControl, RigFactoryError, TaskRecord};
use ffpick::hw::CobottaRig;
use ffpick::hw::virtual_cobotta::Options;
use ffpick::pipeline::TaskEnd;
use ffpick::rig::Rig;
use ffpick::rigs::OpenRigError;
use ffpick::safety::{Guarded, Limits};
use ffpick::sim::SimRig;
use std::time::Instant;

#[test]
fn three_tasks_through_the_virtual_cobotta() {
    let base = cobotta_profile();
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, profile) = serve(&base, sim, Options::default(), |raw| {
        raw.campaign.trials = 3;
        // The 5-DoF-only condition of Table II: no trained model needed in CI.
        raw.campaign.estimation = false;
        raw.campaign.max_attempts = 2;
        raw.campaign.task_budget_s = 40.0;
    });
    let factory = {
        let profile = profile.clone();
        move || -> Result<Box<dyn Rig>, RigFactoryError> {
            let rig = CobottaRig::connect_with(&profile, SLACK_WATCHDOG_MS).map_err(|source| {
                OpenRigError::Cobotta {
                    file: profile.source.display().to_string(),
                    source,
                }
            })?;
            let lim = Limits {
                watchdog_ms: SLACK_WATCHDOG_MS,
                ..Limits::from_profile(&profile)
            };
            Ok(Box::new(Guarded::with_limits(rig, lim)))
        }
    };
    let control = CampaignControl::new();
    let mut records: Vec<TaskRecord> = Vec::new();
    let t0 = Instant::now();
    let end = campaign::run(
        &profile,
        None,
        &factory,
        campaign::Options::default(),
        &control,
        &mut records,
        &|_, _| {},
    )
    .unwrap();
    let wall = t0.elapsed();
    assert_eq!((end.next, end.stopped), (3, false));
    assert_eq!(records.len(), 3);
    for r in &records {
        eprintln!("task {}: {:?}", r.index, r.outcome.end);
        assert!(
            !matches!(r.outcome.end, TaskEnd::RigFault(_)),
            "task {}: {:?}",
            r.index,
            r.outcome.end
        );
        // The real serial link's counters and loop jitter travel with each recorded task.
        let link = r.outcome.link.expect("link health recorded");
        assert!(link.frames_ok > 0 && link.rate_hz > 0.0, "{link:?}");
    }
    let log = server.log();
    eprintln!(
        "3 tasks in {wall:?} wall, {} world samples ({:.1} s)",
        server.samples(),
        server.samples() as f64 * profile.period_s()
    );
    // One session, closed in order; the arm was never halted by a fault.
    assert_eq!(log.iter().filter(|l| *l == "Service_Start").count(), 1);
    assert_eq!(log.last().map(String::as_str), Some("disconnected"));
    assert!(log.iter().any(|l| l == "Service_Stop"));
    assert!(
        !log.iter()
            .any(|l| l.starts_with("halt: watchdog") || l.starts_with("fault")),
        "{:?}",
        log.iter()
            .filter(|l| l.starts_with("halt"))
            .collect::<Vec<_>>()
    );
}
