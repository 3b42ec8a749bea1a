//! Where blind picks hold bolts in the fingertips, against where staged grasps put them: the
//! staged dataset stands in for real picks only if its contact heights cover theirs.
//! `FFPICK_PICK_TASKS=N cargo test --release --test sim_pick_grasps -- --nocapture` prints the
//! measurement over N tasks (default 3).

use crate::common::*;
use ffpick::counting::{CountEstimate, CountEstimator};
use ffpick::estimate::features::{FeatureExtractor, FeatureSpec};
use ffpick::movestop::move_and_stop;
use ffpick::pipeline::{RetryReason, run_task};
use ffpick::profile::Profile;
use ffpick::rig::{Arm, GraspPose, Gripper, GroundTruth, Rig, SensorStream};
use ffpick::sim::SimRig;
use ffpick::sim::inhand::{HeldBolt, held_in_hand};
use ffpick::trace::Trace;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// Says "two or more" every time, so every task makes its full number of blind picks; keeps the
/// last trace so the probe can pair it with what was really held.
struct AlwaysTwo(Arc<Mutex<Option<Trace>>>);
impl CountEstimator for AlwaysTwo {
    fn estimate(&self, t: &Trace) -> Result<CountEstimate, ffpick::counting::CountError> {
        *self.0.lock().unwrap() = Some(t.clone());
        Ok(CountEstimate {
            count: 2,
            votes: [0, 0, 2],
        })
    }
    fn model_hash(&self) -> String {
        "always-two".into()
    }
}

/// The sim rig, noting where held bolts sit whenever the pipeline asks for the truth (after
/// each move-and-stop).
struct Probe {
    rig: SimRig,
    last_trace: Arc<Mutex<Option<Trace>>>,
    seen: Mutex<Vec<(Vec<HeldBolt>, Option<Trace>)>>,
}
impl SensorStream for Probe {
    ffpick::forward_rig!(self.rig => SensorStream);
}
impl Arm for Probe {
    ffpick::forward_rig!(self.rig => Arm);
}
impl Gripper for Probe {
    ffpick::forward_rig!(self.rig => Gripper);
}
impl Rig for Probe {
    ffpick::forward_rig!(self.rig => describe, begin_task, stage_grasp, shutdown);
    fn ground_truth(&self) -> Option<GroundTruth> {
        let held = held_in_hand(&self.rig);
        if !held.is_empty() {
            let trace = self.last_trace.lock().unwrap().take();
            self.seen.lock().unwrap().push((held, trace));
        }
        self.rig.ground_truth()
    }
}

/// Held-bolt sets of blind picks over `tasks` tasks.
fn pick_grasps(p: &Profile, tasks: u64) -> Vec<(Vec<HeldBolt>, Option<Trace>)> {
    let last_trace = Arc::new(Mutex::new(None));
    let mut probe = Probe {
        rig: SimRig::new(p).expect("rig"),
        last_trace: last_trace.clone(),
        seen: Mutex::new(Vec::new()),
    };
    let stop = AtomicBool::new(false);
    let est = AlwaysTwo(last_trace);
    for t in 0..tasks {
        run_task(&mut probe, p, Some(&est), 1000 + t, &stop, &mut |_| {}).expect("task");
    }
    probe.seen.into_inner().unwrap()
}

/// Held-bolt sets of staged single-bolt grasps, `per_pose` seeds in each pose.
fn staged_grasps(p: &Profile, per_pose: u64) -> Vec<(Vec<HeldBolt>, Option<Trace>)> {
    let mut rig = SimRig::new(p).expect("rig");
    let mut out = Vec::new();
    for pose in GraspPose::ALL {
        for s in 0..per_pose {
            rig.begin_task(77 + s).expect("task");
            rig.stage_grasp(1, pose).expect("stage");
            let held = held_in_hand(&rig);
            let start = rig.pose();
            let (trace, _) =
                move_and_stop(&mut rig, p.move_stop(), start, p.period_s(), &mut |_| {})
                    .expect("move");
            out.push((held, Some(trace)));
        }
    }
    out
}

/// Dominant frequency (Hz) and its amplitude of each feature channel of a trace.
fn ringing(p: &Profile, trace: &Trace) -> Vec<(f64, f64)> {
    let spec = FeatureSpec::from_profile(p).expect("spec");
    let fx = FeatureExtractor::new(&spec).expect("extractor");
    let df = spec.bin_hz();
    fx.spectra(trace)
        .expect("spectra")
        .iter()
        .map(|sp| {
            let (k, a) = spec
                .bins()
                .map(|k| (k, sp[k]))
                .fold((0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
            (k as f64 * df, a)
        })
        .collect()
}

fn mean_height(b: &HeldBolt) -> Option<f64> {
    (!b.contacts.is_empty())
        .then(|| b.contacts.iter().map(|c| c.height_mm).sum::<f64>() / b.contacts.len() as f64)
}

fn summary(p: &Profile, tag: &str, sets: &[(Vec<HeldBolt>, Option<Trace>)]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (i, (set, trace)) in sets.iter().enumerate() {
        if let Some(t) = trace {
            let r: Vec<String> = ringing(p, t)
                .iter()
                .map(|(f, a)| format!("{f:5.2} Hz {a:7.4}"))
                .collect();
            println!("{tag} {i:>3} ringing: {}", r.join(" | "));
        }
        for b in set {
            let hs: Vec<f64> = b.contacts.iter().map(|c| c.height_mm).collect();
            let xs: Vec<f64> = b.contacts.iter().map(|c| c.x_mm).collect();
            let (hmin, hmax) = hs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), &h| {
                    (a.min(h), z.max(h))
                });
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
            if !hs.is_empty() {
                lo = lo.min(mean(&hs));
                hi = hi.max(mean(&hs));
            }
            let t = b.pose.translation.vector;
            println!(
                "{tag} {i:>3} of {}: origin ({:6.2} {:6.2} {:6.2}) elev {:6.1} yaw {:6.1}  contact h {:5.2}..{:5.2} mean {:5.2}  x mean {:5.2}  n {}",
                set.len(),
                t.x,
                t.y,
                t.z,
                b.elevation_deg(),
                b.yaw_deg(),
                hmin,
                hmax,
                mean(&hs),
                mean(&xs),
                hs.len()
            );
        }
    }
    println!("{tag}: mean contact height per bolt {lo:.2}..{hi:.2} mm");
    (lo, hi)
}

#[test]
fn staged_grasps_cover_the_contact_heights_of_blind_picks() {
    let tasks: u64 = std::env::var("FFPICK_PICK_TASKS")
        .ok()
        .and_then(|s| s.parse().ok())
        // Three tasks: one alone may hold no bolt at all under the shipped grasp rule.
        .unwrap_or(3);
    let p = profile("m6-sim");
    let picks = pick_grasps(&p, tasks);
    let staged = staged_grasps(&p, 4);
    let (plo, phi) = summary(&p, "pick", &picks);
    let (slo, shi) = summary(&p, "staged", &staged);
    assert!(!picks.is_empty(), "no blind pick held a bolt");
    let held_one = staged.iter().filter(|s| s.0.len() == 1).count();
    assert_eq!(held_one, 16, "a staged bolt fell");
    // Staging stops LOW_MM above the edge and picks were seen down to 0.2 mm: the staged range
    // must reach within 2 mm (a third of an M6 shaft) of the typical pick and span above it.
    // The nominal poses alone touched at 4.9 mm and up.
    let mut hs: Vec<f64> = picks
        .iter()
        .flat_map(|s| s.0.iter())
        .filter_map(mean_height)
        .collect();
    hs.sort_by(f64::total_cmp);
    let median = hs[hs.len() / 2];
    assert!(
        slo <= median + 2.0 && shi >= median,
        "staged {slo:.2}..{shi:.2} mm does not reach picks (median {median:.2} of {plo:.2}..{phi:.2} mm)"
    );
}

#[test]
fn grasps_the_count_rejects_are_dropped_back_into_the_pile() {
    // Every grasp that reaches the move-and-stop is dropped back after it, from the far end of
    // the move. Opened there, a bolt fell on the bin's rim or beyond it about every other time.
    let p = profile("m6-sim");
    let mut rig = SimRig::new(&p).expect("rig");
    let stop = AtomicBool::new(false);
    let est = AlwaysTwo(Arc::new(Mutex::new(None)));
    let mut rejected = 0;
    for t in 0..2 {
        let o = run_task(&mut rig, &p, Some(&est), 2000 + t, &stop, &mut |_| {}).expect("task");
        for a in &o.attempts {
            rejected += u32::from(a.retry == Some(RetryReason::CountNotOne));
            assert_eq!(a.dropped_outside, 0, "task {t}: {a:?}");
        }
    }
    assert!(rejected >= 6, "only {rejected} grasps reached the count");
}
