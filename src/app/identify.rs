//! The sensor check and the finger identification, driven on any rig: the application half of
//! `crate::identify`. Every move goes through the rig the caller opened (behind
//! `safety::Guarded`); what the technician does by hand — putting a known weight between the
//! tips — is the caller's `load` callback (a prompt on the cell, a hung weight on the sim).

use super::AppError;
use crate::identify::finger::Tilt;
use crate::identify::rest::{self, RestReport};
use crate::identify::{self, Identification, IdentifyError, patch};
use crate::motion::{dwell, move_linear};
use crate::movestop::move_and_stop;
use crate::pose::Pose;
use crate::profile::{Axis, MoveStopSection, Profile, SensorOffsets};
use crate::rig::{Rig, RigError};
use crate::sensor::Sample;
use crate::trace::Trace;
use std::path::{Path, PathBuf};

/// Settling after a move or a load change before still samples are read, s.
const SETTLE_S: f64 = 1.0;
/// Closing speed onto the gauge, mm/s: slow, so the force loop stops within a hair of its force.
const GAUGE_CLOSE_MM_S: f64 = 2.0;
/// Longest wait for the jaws to stop, s.
const JAW_TIMEOUT_S: f64 = 15.0;

/// What the technician is asked to do between the tips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// Hang this weight between the tips, g (N bolts of the profile's mass in a tray).
    Weight(f64),
    /// Hold a gauge block between the open tips, centred on them, mm.
    Gauge { width_mm: f64, height_mm: f64 },
    /// Take everything away.
    Clear,
}

/// The grip force the jaws really get for `grasp.close_force_n`: on a COBOTTA the HandMoveH
/// force is a whole percent of its 20 N maximum.
pub fn commanded_force_n(profile: &Profile) -> f64 {
    let f = profile.grasp().close_force_n;
    match profile.rig().kind {
        crate::profile::RigKind::Sim => f,
        crate::profile::RigKind::Cobotta => {
            let max = crate::hw::cobotta::HAND_MAX_FORCE_N;
            (f / max * 100.0).round().clamp(1.0, 100.0) * max / 100.0
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum IdentifyAppError {
    #[error(transparent)]
    App(#[from] AppError),
    #[error(transparent)]
    Rig(#[from] RigError),
    #[error(transparent)]
    Identify(#[from] IdentifyError),
    #[error("sensor check: {0}")]
    Rest(#[from] rest::RestError),
    #[error("writing the profile: {0}")]
    Patch(#[from] patch::PatchError),
    #[error(
        "t1 is read from a squeeze at a known force: set grasp.grip_mode = \"force\" for the \
         identification (a width-mode close leaves the force to the sheet)"
    )]
    WidthGrip,
}

/// Read `seconds` of still samples, `on_sample` seeing each one (the live readout).
pub fn read_still(
    rig: &mut dyn Rig,
    profile: &Profile,
    seconds: f64,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<Vec<Sample>, RigError> {
    let mut v = Vec::new();
    dwell(rig, seconds, profile.period_s(), &mut |s| {
        on_sample(s);
        v.push(*s);
    })?;
    Ok(v)
}

/// The sensor check: hold still for `seconds` with the fingers free and report the rests,
/// noise, saturation, frame rate and warnings.
pub fn sensor_check(
    rig: &mut dyn Rig,
    profile: &Profile,
    seconds: f64,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<(RestReport, Vec<Sample>), IdentifyAppError> {
    let v = read_still(rig, profile, seconds, on_sample)?;
    Ok((rest::check(&v, profile.sensor())?, v))
}

/// Write `profile`'s file with `[sensor.tare]` set to `tare` to `out` (comments kept), load it
/// back and return it. Refuses a report read with a saturated channel.
pub fn write_tare(
    profile: &Profile,
    report: &RestReport,
    out: &Path,
    date: &str,
) -> Result<(Profile, SensorOffsets), IdentifyAppError> {
    if report.any_saturated() {
        let c = report
            .channels
            .iter()
            .position(|c| c.saturated > 0)
            .unwrap_or(0);
        return Err(IdentifyError::Saturated {
            channel: crate::sensor::CHANNELS[c],
            what: "the sensor check".into(),
        }
        .into());
    }
    let tare = report.tare(profile.sensor());
    let text = source_text(profile)?;
    let comment = format!(
        "identified {date} by `ffpick sensors`: rests of {} samples over {:.1} s at {:.1} Hz \
         (d1 {:.3}, d2 {:.3} mm)",
        report.samples,
        report.seconds,
        report.rate_hz,
        report.channels[4].mean,
        report.channels[5].mean
    );
    let new = patch::set_tare(&text, &tare, &comment)?;
    Ok((write_and_load(out, &new)?, tare))
}

fn source_text(profile: &Profile) -> Result<String, AppError> {
    Ok(crate::fsio::read_text(
        &profile.source,
        crate::fsio::FileKind::Profile,
    )?)
}

fn write_and_load(out: &Path, text: &str) -> Result<Profile, AppError> {
    if out.exists() {
        return Err(AppError::File(crate::fsio::FileError::refused(
            out,
            "exists; name another file (nothing written)",
        )));
    }
    // Validate before writing, so a refused profile leaves no file behind.
    Profile::from_toml(text, out)?;
    std::fs::write(out, text).map_err(|e| AppError::io(out, e))?;
    Ok(Profile::load(out)?)
}

/// Where the hand rings: over the source bin, 40 mm clear of its rim, the move along x centred
/// on the bin.
pub fn ringing_start(profile: &Profile) -> Pose {
    let b = &profile.rig().bin;
    let half = profile.move_stop().distance_mm / 2.0;
    Pose {
        x: b.center_mm[0] - half,
        y: b.center_mm[1],
        z: b.center_mm[2] + b.size_mm[2] + 40.0,
        rx: 0.0,
        ry: 0.0,
        rz: 0.0,
    }
}

/// The traces an identification read.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyTraces {
    pub along_x: Trace,
    pub empty: Vec<Sample>,
    pub loaded: Vec<Sample>,
    pub squeezed: Vec<Sample>,
}

/// Travel to `start`, settle, and run one move-and-stop along `axis`; returns its trace and
/// every sample of it (with their saturation bits).
fn ring(
    rig: &mut dyn Rig,
    profile: &Profile,
    axis: Axis,
    start: Pose,
) -> Result<(Trace, Vec<Sample>), RigError> {
    let m = MoveStopSection {
        axis,
        ..profile.move_stop().clone()
    };
    let dt = profile.period_s();
    let here = rig.pose();
    let g = profile.grasp();
    move_linear(
        rig,
        here,
        start,
        g.travel_speed_mm_s,
        m.accel_mm_s2,
        dt,
        &mut |_| {},
    )?;
    dwell(rig, SETTLE_S, dt, &mut |_| {})?;
    let mut seen = Vec::new();
    let (tr, _) = move_and_stop(rig, &m, start, dt, &mut |s| seen.push(*s))?;
    Ok((tr, seen))
}

fn after_stop(profile: &Profile, tr: &Trace, chans: [usize; 2]) -> [Vec<f64>; 2] {
    // `stop_time` already counts the 30 ms tracking lag.
    let t0 = tr.t.first().copied().unwrap_or(0.0)
        + crate::estimate::ringing::stop_time(profile.move_stop());
    chans.map(|c| {
        tr.t.iter()
            .zip(&tr.rows)
            .filter(|(t, _)| **t >= t0)
            .map(|(_, r)| r[c])
            .collect()
    })
}

/// Wait (reading samples) until the jaws stop.
fn wait_jaws(rig: &mut dyn Rig, dt: f64) -> Result<(), RigError> {
    let mut t = 0.0;
    while rig.jaws_busy() {
        if t > JAW_TIMEOUT_S {
            return Err(RigError::Robot(format!(
                "the jaws did not stop within {JAW_TIMEOUT_S} s"
            )));
        }
        rig.next_sample()?;
        t += dt;
    }
    Ok(())
}

/// Identify the finger: ring t2 (a move-and-stop along x) with nothing held; weigh `bolts`
/// bolts of the profile's mass that `stage` puts between the tips; squeeze a gauge of the
/// bolt's shaft width centred on the tips at the profile's grip force for t1. `stage` is the
/// technician (a prompt) or the simulation's stand-in.
pub fn identify<R: Rig>(
    rig: &mut R,
    profile: &Profile,
    bolts: u32,
    stage: &mut dyn FnMut(&mut R, Stage) -> Result<(), AppError>,
) -> Result<(Identification, IdentifyTraces), IdentifyAppError> {
    let dt = profile.period_s();
    let g = profile.grasp();
    rig.open_to(g.open_width_mm, g.open_speed_mm_s)?;
    wait_jaws(rig, dt)?;
    let (along_x, seen_x) = ring(rig, profile, Axis::X, ringing_start(profile))?;
    let f = profile.finger();
    let t2x = after_stop(profile, &along_x, [2, 3]);
    identify::refuse_saturated(&seen_x, &[2, 3], "the t2 ringing")?;
    let t2 = identify::tilt_fit(f, Tilt::T2, [&t2x[0], &t2x[1]], dt)?;
    dwell(rig, SETTLE_S, dt, &mut |_| {})?;
    let empty = read_still(rig, profile, 1.0, &mut |_| {})?;
    let mass_g = bolts as f64 * profile.object().mass_g;
    stage(rig, Stage::Weight(mass_g))?;
    dwell(rig, SETTLE_S, dt, &mut |_| {})?;
    let loaded = read_still(rig, profile, 1.0, &mut |_| {})?;
    stage(rig, Stage::Clear)?;
    let d = identify::d_fit(&empty, &loaded, mass_g)?;
    let gauge_mm = profile.object().screw_diameter_mm;
    if g.width_grip().is_some() {
        return Err(IdentifyAppError::WidthGrip);
    }
    let height_mm = identify::GAUGE_HEIGHT_MM;
    stage(
        rig,
        Stage::Gauge {
            width_mm: gauge_mm,
            height_mm,
        },
    )?;
    let force_n = commanded_force_n(profile);
    rig.grip(g.close_force_n, GAUGE_CLOSE_MM_S)?;
    wait_jaws(rig, dt)?;
    dwell(rig, SETTLE_S, dt, &mut |_| {})?;
    let squeezed = read_still(rig, profile, 1.0, &mut |_| {})?;
    rig.open_to(g.open_width_mm, g.open_speed_mm_s)?;
    wait_jaws(rig, dt)?;
    stage(rig, Stage::Clear)?;
    let t1 = identify::squeeze_fit(f, &empty, &squeezed, force_n, gauge_mm)?;
    Ok((
        Identification { t1, t2, d },
        IdentifyTraces {
            along_x,
            empty,
            loaded,
            squeezed,
        },
    ))
}

/// Write the identified profile to `out` and the traces it used beside it in `<out>.record/`.
pub fn write_identified(
    profile: &Profile,
    id: &Identification,
    traces: &IdentifyTraces,
    out: &Path,
    date: &str,
) -> Result<(Profile, PathBuf), IdentifyAppError> {
    let record = PathBuf::from(format!("{}.record", out.display()));
    let name = record
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let sheet = match profile.finger().sheet {
        crate::profile::SheetShape::Bar => "bar",
        crate::profile::SheetShape::Cross => "cross",
    };
    let text = patch::apply(&source_text(profile)?, &id.edits(sheet, date, &name))?;
    let p = write_and_load(out, &text)?;
    std::fs::create_dir_all(&record).map_err(|e| AppError::io(&record, e))?;
    let put = |file: &str, body: String| -> Result<(), AppError> {
        let path = record.join(file);
        std::fs::write(&path, body).map_err(|e| AppError::io(&path, e))
    };
    put("move-stop-x.csv", traces.along_x.to_csv())?;
    put("squeeze.csv", still_csv(&traces.squeezed))?;
    put("rest-empty.csv", still_csv(&traces.empty))?;
    put("rest-loaded.csv", still_csv(&traces.loaded))?;
    put(
        "identification.json",
        serde_json::to_string_pretty(id).unwrap_or_default(),
    )?;
    Ok((p, record))
}

fn still_csv(v: &[Sample]) -> String {
    let mut tr = Trace::new(0.0);
    for s in v {
        tr.push(s);
    }
    tr.to_csv()
}

/// The simulation's stand-in for the technician's hands: a hung weight, a fixed gauge block.
pub fn stage_on_sim(
    rig: &mut crate::safety::Guarded<crate::sim::SimRig>,
    stage: Stage,
) -> Result<(), AppError> {
    let sim = rig.inner_mut();
    match stage {
        Stage::Weight(g) => sim.hang_weight(g),
        Stage::Gauge {
            width_mm,
            height_mm,
        } => sim.set_gauge(Some([width_mm, height_mm])),
        Stage::Clear => {
            sim.hang_weight(0.0);
            sim.set_gauge(None);
        }
    }
    Ok(())
}
