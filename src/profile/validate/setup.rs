//! The set-up sections: the estimator, the rig, the safety limits and the campaign, each on its
//! own.

use super::checker::Checker;
use super::limits::*;
use super::{BCAP_KEEPALIVE_CAP_MAX_MS, BCAP_TIMEOUT_MAX_MS, CHANNEL_NAMES};
use super::{COLLABORATIVE_SPEED_MM_S, MAX_ACCEL_MM_S2, MAX_JOG_SPEED_MM_S, REACH_BOX_MM};
use crate::profile::raw::*;

pub(super) fn check_estimator(c: &mut Checker<'_>, e: &EstimatorSection) {
    c.non_negative("estimator.band_hz[0]", e.band_hz[0]);
    if e.channels.is_empty() {
        c.fail("estimator.channels", "[]", "must name at least one channel");
    }
    for ch in &e.channels {
        if !CHANNEL_NAMES.contains(&ch.as_str()) {
            c.fail(
                "estimator.channels",
                format!("{ch:?}"),
                format!("must be among {}", CHANNEL_NAMES.join(", ")),
            );
        }
    }
    c.positive_max("estimator.c", e.c, SVM_PARAM_MAX);
    if let Some(m) = e.min_evidence {
        c.within("estimator.min_evidence", m, 1e-6, 10.0);
    }
    if let Some(m) = e.remeasure_margin {
        c.positive_max("estimator.remeasure_margin", m, 10.0);
    }
    c.positive_max("estimator.gamma", e.gamma, SVM_PARAM_MAX);
    c.within("estimator.train_fraction", e.train_fraction, 0.1, 0.95);
    c.count("estimator.cv_folds", e.cv_folds as u64, 2, 20);
    if e.model.trim().is_empty() || e.model.len() > PATH_MAX_BYTES || e.model.contains('\0') {
        c.fail(
            "estimator.model",
            format!("{:?}", e.model),
            format!("must be a file path (at most {PATH_MAX_BYTES} bytes)"),
        );
    }
    c.plain_name("estimator.dataset", &e.dataset);
}

pub(super) fn check_rig(c: &mut Checker<'_>, r: &RigSection) {
    c.bin("rig.bin", &r.bin);
    c.bin("rig.output_bin", &r.output_bin);
    if let Some(sim) = &r.sim {
        c.count("rig.sim.bolts", sim.bolts as u64, 0, 1000);
        c.within("rig.sim.dt_ms", sim.dt_ms, 0.1, 5.0);
        c.count("rig.sim.substeps", sim.substeps as u64, 1, 64);
        c.non_negative_max(
            "rig.sim.bolt_angular_damping",
            sim.bolt_angular_damping,
            SIM_DAMPING_MAX,
        );
    }
    match r.kind {
        RigKind::Sim if r.sim.is_none() => c.fail(
            "rig.sim",
            "missing",
            "rig.kind = \"sim\" needs a [rig.sim] table",
        ),
        RigKind::Sim => {}
        RigKind::Cobotta => match &r.cobotta {
            None => c.fail(
                "rig.cobotta",
                "missing",
                "rig.kind = \"cobotta\" needs a [rig.cobotta] table",
            ),
            Some(cb) => check_cobotta(c, cb),
        },
    }
}

fn check_cobotta(c: &mut Checker<'_>, cb: &CobottaRigSection) {
    if cb.bcap_addr.parse::<std::net::SocketAddr>().is_err() && !cb.bcap_addr.contains(':') {
        c.fail(
            "rig.cobotta.bcap_addr",
            format!("{:?}", cb.bcap_addr),
            "must be host:port",
        );
    }
    for (i, p) in cb.sensor_ports.iter().enumerate() {
        if p.trim().is_empty() {
            c.fail(
                &format!("rig.cobotta.sensor_ports[{i}]"),
                "\"\"",
                "must name a serial port",
            );
        }
    }
    c.count("rig.cobotta.baud", cb.baud as u64, 1200, 4_000_000);
    if cb.frame != "csv" {
        c.fail(
            "rig.cobotta.frame",
            format!("{:?}", cb.frame),
            "must be \"csv\"",
        );
    }
    for (i, v) in cb.ext_speed_pct.iter().enumerate() {
        c.within(&format!("rig.cobotta.ext_speed_pct[{i}]"), *v, 1.0, 100.0);
    }
    c.count(
        "rig.cobotta.timeout_ms",
        cb.timeout_ms,
        10,
        BCAP_TIMEOUT_MAX_MS,
    );
    c.count(
        "rig.cobotta.keepalive_cap_ms",
        cb.keepalive_cap_ms,
        cb.timeout_ms,
        BCAP_KEEPALIVE_CAP_MAX_MS,
    );
}

pub(super) fn check_safety(c: &mut Checker<'_>, sf: &SafetySection) {
    for i in 0..3 {
        let (lo, hi) = (REACH_BOX_MM.0[i], REACH_BOX_MM.1[i]);
        let (min, max) = (sf.workspace_min_mm[i], sf.workspace_max_mm[i]);
        c.within(&format!("safety.workspace_min_mm[{i}]"), min, lo, hi);
        c.within(&format!("safety.workspace_max_mm[{i}]"), max, lo, hi);
        c.larger(
            &format!("safety.workspace_max_mm[{i}]"),
            max,
            "safety.workspace_min_mm",
            min,
        );
    }
    c.within(
        "safety.max_speed_mm_s",
        sf.max_speed_mm_s,
        1.0,
        COLLABORATIVE_SPEED_MM_S,
    );
    c.within(
        "safety.max_accel_mm_s2",
        sf.max_accel_mm_s2,
        1.0,
        MAX_ACCEL_MM_S2,
    );
}

/// The cell's jog speed, home pose (inside the safety box) and dry-run scale.
pub(super) fn check_cell(c: &mut Checker<'_>, cell: &CellSection, sf: &SafetySection) {
    c.within(
        "cell.jog_speed_mm_s",
        cell.jog_speed_mm_s,
        0.1,
        MAX_JOG_SPEED_MM_S,
    );
    if let Some(h) = cell.home_mm {
        for (i, v) in h.iter().enumerate() {
            let (lo, hi) = (sf.workspace_min_mm[i], sf.workspace_max_mm[i]);
            c.within(&format!("cell.home_mm[{i}]"), *v, lo, hi);
        }
    }
    if let Some(rz) = cell.home_rz_deg {
        c.within("cell.home_rz_deg", rz, -180.0, 180.0);
    }
    if let Some(pct) = cell.dry_run_pct {
        c.within("cell.dry_run_pct", pct, 1.0, 100.0);
    }
}

pub(super) fn check_campaign(c: &mut Checker<'_>, cp: &CampaignSection) {
    c.count("campaign.trials", cp.trials as u64, 1, 1_000_000);
    c.count("campaign.max_attempts", cp.max_attempts as u64, 1, 100);
    c.positive_max(
        "campaign.task_budget_s",
        cp.task_budget_s,
        TASK_BUDGET_MAX_S,
    );
}
