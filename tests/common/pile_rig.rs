//! The tests' pile rig and its count estimator, shared by the pipeline, campaign and teaching
//! tests. [`PileRig`] is a toy pick world without physics — a seeded smooth pile surface, bolts as
//! points on it, a damped-spring fingertip that rings with the bolts held — and [`FreqEstimator`]
//! reads the ringing frequency off the trace. Enough geometry to drive every branch of the state
//! machine deterministically and fast; the real simulation is `ffpick::sim`, and the library's
//! `ffpick::rigs::kinematic` is a bare arm with no pile at all.

use super::profile;
use ffpick::counting::{CountEstimate, CountEstimator};
use ffpick::pipeline::{Event, TaskOutcome, run_task};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, Gripper, GroundTruth, Rig, RigError, SensorStream};
use ffpick::rng::Rng;
use ffpick::sensor::{Deflection, Sample, Tk01};
use ffpick::trace::Trace;
use nalgebra::Point3;

/// A small campaign profile: few attempts, short budget.
pub fn small_campaign(name: &str, trials: u32, estimation: bool) -> Profile {
    profile(name)
        .edited(|r| {
            r.campaign.trials = trials;
            r.campaign.estimation = estimation;
            r.campaign.max_attempts = 4;
            r.campaign.task_budget_s = 60.0;
            // The pile rig's jaws stand one shaft diameter apart per bolt caught and its sheets
            // carry each bolt's weight, so a shipped width or load bound would drop back every
            // double these tests count on; the width and load tests set their own.
            r.grasp.max_grip_width_mm = None;
            r.grasp.max_load_bolts = None;
        })
        .unwrap()
}

/// One task on `rig` with the profile's condition ([`FreqEstimator`] when estimation is on):
/// its outcome and every event it sent, in order.
pub fn run_recorded(rig: &mut dyn Rig, p: &Profile, seed: u64) -> (TaskOutcome, Vec<Event>) {
    let est = FreqEstimator::new(p);
    let est: Option<&dyn CountEstimator> = p.campaign().estimation.then_some(&est as _);
    let mut events = vec![];
    let stop = std::sync::atomic::AtomicBool::new(false);
    let out = run_task(rig, p, est, seed, &stop, &mut |e| events.push(e.clone())).unwrap();
    (out, events)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Where {
    Pile,
    Held,
    Output,
    Lost,
}

/// Ringing frequency of the fingertip holding `n` bolts (shared by rig and estimator).
pub fn ring_hz(p: &Profile, n: usize) -> f64 {
    let ratio = p.object().mass_g / p.finger().tip_mass_g;
    20.0 / (1.0 + n as f64 * ratio * 0.35).sqrt()
}

pub struct PileRig {
    p: Profile,
    tk: Tk01,
    pile_seed: u64,
    bolts0: Vec<[f64; 2]>,
    bolts: Vec<([f64; 2], Where)>,
    phase: [f64; 2],
    noise: Rng,
    seq: u64,
    t: f64,
    pose: Pose,
    prev_pose: [Pose; 2],
    width: f64,
    width_target: f64,
    jaw_speed: f64,
    gripping: bool,
    /// t2 oscillator state (angle °, rate °/s).
    ring: (f64, f64),
    /// Tasks begun; lets tests check that tasks are independent.
    pub tasks_begun: u32,
    /// Refuse every servo after this many samples (to test rig faults).
    pub fail_after: Option<u64>,
}

impl PileRig {
    pub fn new(p: &Profile) -> PileRig {
        let sim = p.rig().sim.clone().expect("sim profile");
        let bin = &p.rig().bin;
        let mut r = Rng::new(sim.seed);
        let n = sim.bolts.min(80);
        let bolts0 = (0..n)
            .map(|_| {
                [
                    bin.center_mm[0] + r.range(-0.5, 0.5) * bin.size_mm[0],
                    bin.center_mm[1] + r.range(-0.5, 0.5) * bin.size_mm[1],
                ]
            })
            .collect();
        let phase = [
            r.range(0.0, std::f64::consts::TAU),
            r.range(0.0, std::f64::consts::TAU),
        ];
        let mut k = PileRig {
            p: p.clone(),
            tk: Tk01::new(p.sensor()),
            pile_seed: sim.seed,
            bolts0,
            bolts: vec![],
            phase,
            noise: Rng::new(0),
            seq: 0,
            t: 0.0,
            pose: Pose::default(),
            prev_pose: [Pose::default(); 2],
            width: 0.0,
            width_target: 0.0,
            jaw_speed: 1.0,
            gripping: false,
            ring: (0.0, 0.0),
            tasks_begun: 0,
            fail_after: None,
        };
        k.reset(0);
        k
    }

    fn reset(&mut self, seed: u64) {
        self.bolts = self.bolts0.iter().map(|b| (*b, Where::Pile)).collect();
        self.noise = Rng::new(seed);
        self.seq = 0;
        self.t = 0.0;
        let bin = &self.p.rig().bin;
        self.pose = Pose::at(bin.center_mm[0], bin.center_mm[1] + 60.0, 80.0);
        self.prev_pose = [self.pose; 2];
        self.width = 0.0;
        self.width_target = 0.0;
        self.gripping = false;
        self.ring = (0.0, 0.0);
    }

    /// Pile surface height at (x, y): a seeded smooth relief 6–14 mm above the floor.
    fn surface(&self, x: f64, y: f64) -> f64 {
        let floor = self.p.rig().bin.center_mm[2];
        floor + 10.0 + 4.0 * (x / 9.0 + self.phase[0]).sin() * (y / 7.0 + self.phase[1]).cos()
    }

    fn slope(&self, x: f64, y: f64) -> (f64, f64) {
        let h = 0.05;
        (
            (self.surface(x + h, y) - self.surface(x - h, y)) / (2.0 * h),
            (self.surface(x, y + h) - self.surface(x, y - h)) / (2.0 * h),
        )
    }

    fn held(&self) -> usize {
        self.bolts.iter().filter(|b| b.1 == Where::Held).count()
    }

    /// Tip bottom centre of finger i (0 on +y) in the base frame.
    fn tip(&self, i: usize) -> Point3<f64> {
        let off = self.width / 2.0 + self.p.finger().tip_size_mm[1] / 2.0;
        let y = if i == 0 { off } else { -off };
        self.pose.to_isometry() * Point3::new(0.0, y, 0.0)
    }

    fn hand_local(&self, xy: [f64; 2]) -> (f64, f64) {
        let inv = self.pose.to_isometry().inverse();
        let q = inv * Point3::new(xy[0], xy[1], self.pose.z);
        (q.x, q.y)
    }

    fn in_bin(bin: &ffpick::profile::BinSection, x: f64, y: f64) -> bool {
        (x - bin.center_mm[0]).abs() < bin.size_mm[0] / 2.0
            && (y - bin.center_mm[1]).abs() < bin.size_mm[1] / 2.0
    }

    fn release(&mut self) {
        let (x, y) = (self.pose.x, self.pose.y);
        let to = if Self::in_bin(&self.p.rig().output_bin, x, y) {
            Where::Output
        } else if Self::in_bin(&self.p.rig().bin, x, y) {
            Where::Pile
        } else {
            Where::Lost
        };
        for b in self.bolts.iter_mut().filter(|b| b.1 == Where::Held) {
            *b = ([x, y], to);
        }
        self.gripping = false;
    }
}

impl SensorStream for PileRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        let dt = self.p.period_s();
        self.t += dt;
        self.seq += 1;
        // Jaws.
        let step = self.jaw_speed * dt;
        self.width += (self.width_target - self.width).clamp(-step, step);
        // t2 ringing driven by the hand's acceleration along its x.
        let [p1, p2] = self.prev_pose;
        let ax = ((self.pose.x - p1.x) - (p1.x - p2.x)) / (dt * dt);
        self.prev_pose = [self.pose, p1];
        let n = self.held();
        let w = std::f64::consts::TAU * ring_hz(&self.p, n);
        let (mut th, mut om) = self.ring;
        for _ in 0..10 {
            let h = dt / 10.0;
            om += (-ax * 3.0 - 2.0 * 0.02 * w * om - w * w * th) * h;
            th += om * h;
        }
        self.ring = (th, om);
        // Contact with the pile.
        let mut defl = [Deflection::default(); 2];
        for (i, d) in defl.iter_mut().enumerate() {
            let tip = self.tip(i);
            let pen = (self.surface(tip.x, tip.y) - tip.z).max(0.0);
            let (sx, sy) = self.slope(tip.x, tip.y);
            let c = pen.min(1.0) * 20.0;
            *d = Deflection {
                t1_deg: -sy * c,
                t2_deg: -sx * c + th,
                depression_mm: pen,
            };
        }
        if self.gripping && n > 0 {
            defl[0].t1_deg += 3.0;
            defl[1].t1_deg -= 3.0;
            // The held bolts hang on the two sheets' d springs.
            for d in &mut defl {
                d.depression_mm -= n as f64 * self.p.bolt_load_mm() / 2.0;
            }
        }
        Ok(self
            .tk
            .sample(self.seq, self.t, defl, Some(&mut self.noise)))
    }
}

impl Arm for PileRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        if let Some(n) = self.fail_after
            && self.seq > n
        {
            return Err(RigError::Refused("test fault".into()));
        }
        let s = self.p.safety();
        if !target.within(&s.workspace_min_mm, &s.workspace_max_mm) {
            return Err(RigError::Refused(format!(
                "outside the workspace: {target}"
            )));
        }
        self.pose = target;
        Ok(())
    }
    fn pose(&self) -> Pose {
        self.pose
    }
    fn halt(&mut self) -> Result<(), RigError> {
        Ok(())
    }
}

impl Gripper for PileRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if self.gripping {
            self.release();
        }
        self.width_target = width_mm;
        self.jaw_speed = speed_mm_s;
        Ok(())
    }
    fn grip(&mut self, _force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        // Bolts between the tips, with both tips pressed into the pile, are caught.
        let inserted = (0..2).all(|i| {
            let t = self.tip(i);
            self.surface(t.x, t.y) > t.z
        });
        let half_x = self.p.finger().tip_size_mm[0] / 2.0;
        let half_y = (self.width / 2.0 - self.p.object().head_diameter_mm / 2.0).max(0.0);
        let mut caught = 0;
        for k in 0..self.bolts.len() {
            let (xy, w) = self.bolts[k];
            let (u, v) = self.hand_local(xy);
            if inserted && w == Where::Pile && u.abs() < half_x && v.abs() < half_y && caught < 3 {
                self.bolts[k].1 = Where::Held;
                caught += 1;
            }
        }
        self.gripping = true;
        // The jaws stop on the shafts side by side.
        self.width_target = caught as f64 * self.p.object().screw_diameter_mm;
        self.jaw_speed = speed_mm_s;
        Ok(())
    }
    fn jaw_width(&self) -> f64 {
        self.width
    }
    fn jaws_busy(&self) -> bool {
        (self.width - self.width_target).abs() > 1e-9
    }
}

impl Rig for PileRig {
    fn describe(&self) -> String {
        format!("pile test rig, pile seed {}", self.pile_seed)
    }
    fn begin_task(&mut self, task_seed: u64) -> Result<(), RigError> {
        self.tasks_begun += 1;
        self.reset(task_seed);
        Ok(())
    }
    fn ground_truth(&self) -> Option<GroundTruth> {
        let count = |w| self.bolts.iter().filter(|b| b.1 == w).count() as u32;
        Some(GroundTruth {
            held: count(Where::Held),
            in_output_bin: count(Where::Output),
            lost: count(Where::Lost),
        })
    }
}

/// Counts bolts from the ringing frequency of t21 after the stop (zero crossings).
pub struct FreqEstimator {
    pub hz: [f64; 3],
}

impl FreqEstimator {
    pub fn new(p: &Profile) -> FreqEstimator {
        FreqEstimator {
            hz: [ring_hz(p, 0), ring_hz(p, 1), ring_hz(p, 2)],
        }
    }
}

impl CountEstimator for FreqEstimator {
    fn estimate(&self, trace: &Trace) -> Result<CountEstimate, ffpick::counting::CountError> {
        let x = trace.channel(2);
        let tail = &x[x.len() * 35 / 100..x.len() * 75 / 100];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        // Schmitt trigger: quantisation steps and noise do not count as crossings.
        let (mut side, mut crossings) = (0i8, 0usize);
        for v in tail {
            let s = if *v > mean + 0.15 {
                1
            } else if *v < mean - 0.15 {
                -1
            } else {
                0
            };
            if s != 0 && s != side {
                if side != 0 {
                    crossings += 1;
                }
                side = s;
            }
        }
        let f = crossings as f64 / 2.0 / (tail.len() as f64 * trace.period_s);
        let count = (0..3)
            .min_by(|&a, &b| {
                (self.hz[a] - f)
                    .abs()
                    .partial_cmp(&(self.hz[b] - f).abs())
                    .unwrap()
            })
            .unwrap() as u32;
        let mut votes = [0; 3];
        votes[count as usize] = 2;
        Ok(CountEstimate { count, votes })
    }
    fn model_hash(&self) -> String {
        "freq-test-estimator".into()
    }
}
