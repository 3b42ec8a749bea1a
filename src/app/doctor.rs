//! `ffpick doctor`: is the real cell ready? One line per check — the controller reachable, a
//! b-CAP session, the arm's and the gripper's state, each TK-01 port opened and its frames over
//! a few seconds, the profile's workspace within the arm's reach — each `ok` or what to do.
//! Nothing moves: the session reads, it never takes the arm.

use crate::hw::probe::{PortListen, SessionProbe, listen_port, probe_session};
use crate::pose::Pose;
use crate::profile::{CobottaRigSection, Profile};
use crate::sensor::Tk01;
use std::time::Duration;

/// The COBOTTA's reach from its base axis, mm (DENSO CVR038 data sheet: 342.5 mm; assumption
/// until checked against the arm's own `OutRange`).
pub const COBOTTA_REACH_MM: f64 = 342.5;
/// A port below this share of its nominal frame rate is not streaming as it should.
pub const MIN_RATE_SHARE: f64 = 0.9;
/// Bad frames (malformed or out of range) above this share of all frames fail the check.
pub const MAX_BAD_SHARE: f64 = 0.01;

#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Ok(String),
    /// What is wrong and what to do.
    Fail(String),
    /// Not checked because an earlier check failed (counts as not ok).
    Skipped(String),
}

/// One line of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    pub what: String,
    pub verdict: Verdict,
}

impl Check {
    pub fn is_ok(&self) -> bool {
        matches!(self.verdict, Verdict::Ok(_))
    }
}

impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (tag, text) = match &self.verdict {
            Verdict::Ok(t) => ("ok", t),
            Verdict::Fail(t) => ("FAIL", t),
            Verdict::Skipped(t) => ("skipped", t),
        };
        write!(f, "{:<22} {tag}: {text}", self.what)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DoctorError {
    #[error("doctor checks a real cell, and {0} has no [rig.cobotta] table")]
    NotACell(String),
}

/// Run every check; the sensor ports are listened to for `listen` (both at once).
pub fn doctor(profile: &Profile, listen: Duration) -> Result<Vec<Check>, DoctorError> {
    let cfg = profile
        .rig()
        .cobotta
        .as_ref()
        .ok_or_else(|| DoctorError::NotACell(profile.source.display().to_string()))?;
    let tk = Tk01::new(profile.sensor());
    // The ports stream while the controller is probed.
    let ports = std::thread::scope(|s| {
        let listens: Vec<_> = cfg
            .sensor_ports
            .iter()
            .map(|p| s.spawn(|| listen_port(p, cfg.baud, &tk, listen)))
            .collect();
        let session = probe_session(
            &cfg.bcap_addr,
            &cfg.controller_host,
            Duration::from_millis(cfg.timeout_ms),
        );
        let ports: Vec<Result<PortListen, String>> = listens
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("listener panicked".into())))
            .collect();
        (session, ports)
    });
    let (session, ports) = ports;
    let mut out = session_checks(cfg, profile, &session);
    for (i, r) in ports.iter().enumerate() {
        out.extend(port_checks(i, cfg, profile, r));
    }
    out.push(reach_check(profile));
    Ok(out)
}

fn check(what: impl Into<String>, verdict: Verdict) -> Check {
    Check {
        what: what.into(),
        verdict,
    }
}

fn session_checks(cfg: &CobottaRigSection, profile: &Profile, p: &SessionProbe) -> Vec<Check> {
    let src = profile.source.display();
    let skipped = |why: &str| Verdict::Skipped(why.to_string());
    let reach = match &p.reach {
        Ok(t) => Verdict::Ok(format!(
            "{} answers (TCP connect {:.1} ms)",
            cfg.bcap_addr,
            t.as_secs_f64() * 1e3
        )),
        Err(e) => Verdict::Fail(format!(
            "cannot connect to {e}: is the controller on, cabled, and at rig.cobotta.bcap_addr? \
             (the virtual one: `ffpick sim-cobotta --profile {src}`)"
        )),
    };
    let session = match &p.session {
        Some(Ok(())) => Verdict::Ok(format!(
            "Service_Start, Controller_Connect {:?}, Controller_GetRobot answered",
            cfg.controller_host
        )),
        Some(Err(e)) => Verdict::Fail(format!(
            "{e}: check rig.cobotta.controller_host and that no other program holds the b-CAP \
             session"
        )),
        None => skipped("the controller is not reachable"),
    };
    let arm = match &p.arm {
        Some(Ok((pose, fig))) => arm_verdict(profile, pose, *fig),
        Some(Err(e)) => Verdict::Fail(format!("CurPos: {e}: clear the controller's error")),
        None => skipped("no b-CAP session"),
    };
    let gripper = match &p.gripper {
        Some(Ok(w)) => Verdict::Ok(format!("jaws at {w:.1} mm")),
        Some(Err(e)) => Verdict::Fail(format!(
            "HandCurPos: {e}: is the electric gripper connected and set up on the controller?"
        )),
        None => skipped("no b-CAP session"),
    };
    vec![
        check("controller", reach),
        check("b-CAP session", session),
        check("arm", arm),
        check("gripper", gripper),
    ]
}

fn arm_verdict(profile: &Profile, pose: &Pose, fig: i32) -> Verdict {
    let s = profile.safety();
    let inside = (0..3).all(|i| {
        let v = [pose.x, pose.y, pose.z][i];
        v >= s.workspace_min_mm[i] && v <= s.workspace_max_mm[i]
    });
    if inside {
        Verdict::Ok(format!("at {pose}, figure {fig}, inside the workspace box"))
    } else {
        Verdict::Fail(format!(
            "at {pose}, outside the workspace box {:?}..{:?} mm: jog it inside (teach pendant) \
             before anything runs",
            s.workspace_min_mm, s.workspace_max_mm
        ))
    }
}

fn port_checks(
    i: usize,
    cfg: &CobottaRigSection,
    profile: &Profile,
    r: &Result<PortListen, String>,
) -> Vec<Check> {
    let port = &cfg.sensor_ports[i];
    let finger = i + 1;
    let opened = match r {
        Ok(_) => Verdict::Ok(format!("{port} opened at {} baud", cfg.baud)),
        Err(e) => Verdict::Fail(format!(
            "{e}: is TK-01 {finger} plugged in, and is rig.cobotta.sensor_ports[{i}] its port? \
             (the virtual one links it while `ffpick sim-cobotta` runs)"
        )),
    };
    let frames = match r {
        Ok(l) => frames_verdict(l, profile, cfg),
        Err(_) => Verdict::Skipped("the port did not open".into()),
    };
    vec![
        check(format!("TK-01 {finger} port"), opened),
        check(format!("TK-01 {finger} frames"), frames),
    ]
}

fn frames_verdict(l: &PortListen, profile: &Profile, cfg: &CobottaRigSection) -> Verdict {
    let nominal = 1.0 / profile.period_s();
    let bad = l.malformed + l.out_of_range;
    let all = l.frames_ok + bad;
    let said = format!(
        "{:.1} Hz ({:.0} nominal), {} malformed, {} out of range over {:.1} s",
        l.rate_hz(),
        nominal,
        l.malformed,
        l.out_of_range,
        l.over_s
    );
    if all == 0 {
        Verdict::Fail(format!(
            "no frames in {:.1} s: is the sensor powered and streaming, and is {} baud its rate \
             (rig.cobotta.baud)?",
            l.over_s, cfg.baud
        ))
    } else if l.frames_ok == 0 || bad as f64 > MAX_BAD_SHARE * all as f64 {
        Verdict::Fail(format!(
            "{said}: bytes arrive but do not read as `t1,t2,d` frames in range: check \
             rig.cobotta.baud, rig.cobotta.frame and the [sensor] ranges"
        ))
    } else if l.rate_hz() < MIN_RATE_SHARE * nominal {
        Verdict::Fail(format!(
            "{said}: too slow for the {:.0} ms control step: check the sensor's output rate",
            profile.period_s() * 1e3
        ))
    } else {
        Verdict::Ok(said)
    }
}

/// Every corner of the workspace box within the arm's reach from its base axis.
fn reach_check(profile: &Profile) -> Check {
    let s = profile.safety();
    let (lo, hi) = (s.workspace_min_mm, s.workspace_max_mm);
    let far = [lo[0], hi[0]]
        .into_iter()
        .flat_map(|x| [lo[1], hi[1]].into_iter().map(move |y| (x, y, x.hypot(y))))
        .max_by(|a, b| a.2.total_cmp(&b.2))
        .unwrap_or((0.0, 0.0, 0.0));
    let verdict = if far.2 <= COBOTTA_REACH_MM {
        Verdict::Ok(format!(
            "the box {lo:?}..{hi:?} mm lies within the arm's {COBOTTA_REACH_MM} mm reach \
             (farthest corner {:.1} mm)",
            far.2
        ))
    } else {
        Verdict::Fail(format!(
            "the box's corner ({:.0}, {:.0}) mm is {:.1} mm from the base axis, beyond the arm's \
             {COBOTTA_REACH_MM} mm reach: shrink safety.workspace_min_mm / workspace_max_mm (or \
             teach the box)",
            far.0, far.1, far.2
        ))
    };
    check("workspace", verdict)
}
