//! The profile's sections exactly as written in TOML. Units are in the key names.

#![warn(missing_docs)]

use serde::de::{Deserializer, Error as _, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;

/// A fixed-length array that refuses extra elements (serde's own array impl stops reading after
/// N and silently drops the rest). Stops at the first extra element, so a huge array costs no
/// more than the TOML parse already did.
fn exact<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct Exact<T, const N: usize>(PhantomData<T>);
    impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for Exact<T, N> {
        type Value = [T; N];
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "an array of exactly {N} values")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut v = Vec::with_capacity(N);
            while let Some(x) = seq.next_element::<T>()? {
                if v.len() == N {
                    return Err(A::Error::custom(format!(
                        "more than {N} values; expected exactly {N}"
                    )));
                }
                v.push(x);
            }
            let got = v.len();
            v.try_into()
                .map_err(|_| A::Error::invalid_length(got, &self))
        }
    }
    d.deserialize_seq(Exact::<T, N>(PhantomData))
}

/// [`exact`] for an optional array.
fn exact_opt<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    exact(d).map(Some)
}

/// One profile file: every section of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProfile {
    /// The picked part.
    pub object: ObjectSection,
    /// The F-Finger: sheet and fingertip.
    pub finger: FingerSection,
    /// The TK-01 proximity sensor.
    pub sensor: SensorSection,
    /// The 5-DoF feedback of the descent (Eqs. 1–5).
    pub control: ControlSection,
    /// Closing, the grasp checks (Eq. 6), lifting and the count checks.
    pub grasp: GraspSection,
    /// The move-and-stop that makes a grasp ring.
    pub move_stop: MoveStopSection,
    /// The count estimator (FFT features, RBF SVM).
    pub estimator: EstimatorSection,
    /// The rig: simulated or COBOTTA, and the bins.
    pub rig: RigSection,
    /// Limits every arm move is checked against.
    pub safety: SafetySection,
    /// Campaign defaults (paper Table II).
    pub campaign: CampaignSection,
    /// Moving the arm by hand and the taught home pose (absent: the defaults below).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<CellSection>,
}

/// The picked part (paper Table I).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    /// Name of the part, e.g. "M6"; models and datasets are made for one.
    pub name: String,
    /// Shaft diameter, mm (paper Table I).
    pub screw_diameter_mm: f64,
    /// Head diameter (across the hexagon's corners in the sim), mm.
    pub head_diameter_mm: f64,
    /// Head height, mm.
    pub head_height_mm: f64,
    /// Shaft length under the head, mm.
    pub length_mm: f64,
    /// Mass of one part, g (paper Table I); the weighing check divides by it.
    pub mass_g: f64,
    /// Coulomb friction coefficient of the part against fingertips and other parts.
    pub friction: f64,
}

/// Which compliant sheet the F-Finger carries (paper Fig. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SheetShape {
    /// A bar along the grasp direction: rings more (paper §IV-A).
    Bar,
    /// A cross with arms both ways: stiffer in t2 and better damped.
    Cross,
}

/// The F-Finger: compliant sheet and aluminium fingertip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerSection {
    /// Which compliant sheet the finger carries: the bar rings more (paper §IV-A).
    pub sheet: SheetShape,
    /// Thickness of the rubber sheet, mm (paper §III-A).
    pub sheet_thickness_mm: f64,
    /// Fingertip plate x (width), y (thickness, the grasp direction), z (height).
    #[serde(deserialize_with = "exact")]
    pub tip_size_mm: [f64; 3],
    /// Mass of one fingertip plate, g: with its size it sets how the finger rings.
    pub tip_mass_g: f64,
    /// Distance from the sheet (sensor) down to the fingertip centre.
    pub tip_hang_mm: f64,
    /// Coulomb friction coefficient of the fingertip against the parts.
    pub tip_friction: f64,
    /// Spring-dampers of the bar-shaped sheet.
    pub bar: SheetSection,
    /// Spring-dampers of the cross-shaped sheet.
    pub cross: SheetSection,
}

/// Spring-dampers of the three compliant DoFs of one sheet shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SheetSection {
    /// Stiffness of the rotation about hand x (t1, the grasp-force direction), N·m/rad.
    pub t1_stiffness_nm_per_rad: f64,
    /// Damping of t1, N·m·s/rad.
    pub t1_damping_nms_per_rad: f64,
    /// Stiffness of the rotation about hand y (t2, rings on the move-and-stop), N·m/rad.
    pub t2_stiffness_nm_per_rad: f64,
    /// Damping of t2, N·m·s/rad.
    pub t2_damping_nms_per_rad: f64,
    /// Stiffness of the translation along hand z (d, depression), N/m.
    pub d_stiffness_n_per_m: f64,
    /// Damping of d, N·s/m.
    pub d_damping_ns_per_m: f64,
}

/// TK-01 proximity sensor model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Sample period, ms (the TK-01 runs at 200 Hz: 5 ms).
    pub period_ms: f64,
    /// Tilt reading range, ± degrees; beyond it the reading clamps and is flagged saturated.
    pub tilt_range_deg: f64,
    /// Tilt quantisation step, degrees.
    pub tilt_step_deg: f64,
    /// Lowest depression reading (the floor of the d range), mm.
    pub depression_min_mm: f64,
    /// Highest depression reading, mm.
    pub depression_max_mm: f64,
    /// Depression quantisation step, mm.
    pub depression_step_mm: f64,
    /// Reading of an unloaded finger (the sheet's rest gap seen by the sensor).
    pub depression_rest_mm: f64,
    /// Standard deviation of the seeded tilt noise (sim), degrees.
    pub tilt_noise_deg: f64,
    /// Standard deviation of the seeded depression noise (sim), mm.
    pub depression_noise_mm: f64,
    /// Rest offsets of each finger's channels, subtracted from every reading before Eqs. 1–6 and
    /// the features (absent: none). `ffpick sensors --tare` measures them; d's offset is the
    /// rest reading minus `depression_rest_mm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tare: Option<SensorOffsets>,
    /// `ffpick sensors` warns when an unloaded sheet's d rests within this of the floor
    /// (`depression_min_mm`) or the ceiling (`depression_max_mm`), mm (absent: 0.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_margin_mm: Option<f64>,
}

/// Per-finger rest offsets of the TK-01 channels.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorOffsets {
    /// Finger 1 (on +y).
    #[serde(default)]
    pub finger1: ChannelOffsets,
    /// Finger 2 (on −y).
    #[serde(default)]
    pub finger2: ChannelOffsets,
}

/// One finger's channel offsets: what it reads at rest beyond the ideal reading.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelOffsets {
    /// t1 at rest, degrees.
    #[serde(default)]
    pub t1_deg: f64,
    /// t2 at rest, degrees.
    #[serde(default)]
    pub t2_deg: f64,
    /// d at rest minus the nominal rest reading, mm.
    #[serde(default)]
    pub d_mm: f64,
}

impl SensorOffsets {
    /// The offsets of finger `i` (0 = finger 1).
    pub fn finger(&self, i: usize) -> &ChannelOffsets {
        if i == 0 { &self.finger1 } else { &self.finger2 }
    }

    /// True when every offset is zero (then nothing is added or subtracted, bit for bit).
    pub fn is_zero(&self) -> bool {
        *self == SensorOffsets::default()
    }
}

/// 5-DoF feedback, paper Eqs. 1–5. Gains are per 5 ms cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    /// mm of hand x per degree of (t21 + t22).
    pub kx: f64,
    /// mm of hand y per degree of (t11 + t12).
    pub ky: f64,
    /// mm of hand y per mm of (d1 − d2), added to Eq. 2: a tip resting on a bolt while the other
    /// hangs is walked outward off it, so the bolt comes between the tips and the tip drops into
    /// the gap beyond (§III-C.3). 0 is the paper's Eq. 2 as printed.
    #[serde(default)]
    pub kyd: f64,
    /// mm of hand z per mm of (d1 + d2 − d_ref).
    pub kz: f64,
    /// degrees of rotation about hand x per mm of (d1 − d2).
    pub krx: f64,
    /// degrees of rotation about hand z per degree of (t21 − t22).
    pub krz: f64,
    /// Target total depression d1 + d2, mm.
    pub d_ref_mm: f64,
    /// Largest commanded translation per cycle, mm.
    pub max_step_mm: f64,
    /// Largest commanded rotation per cycle, degrees.
    pub max_step_deg: f64,
    /// Blind descent speed, mm/s; it also caps the feedback's downward ΔDz per cycle.
    pub approach_speed_mm_s: f64,
    /// Feedback has converged when every residual of Eqs. 1–5 is inside its tolerance and both
    /// sheets are loaded for `converge_cycles` consecutive cycles. Eq. 3: |d1 + d2 − d_ref|, mm.
    pub converge_tol_mm: f64,
    /// Eq. 1: |t21 + t22|, degrees.
    #[serde(default = "default_tol_dx_deg")]
    pub converge_tol_dx_deg: f64,
    /// Eq. 2: |t11 + t12|, degrees.
    #[serde(default = "default_tol_dy_deg")]
    pub converge_tol_dy_deg: f64,
    /// Eq. 4: |d1 − d2|, mm.
    #[serde(default = "default_tol_rx_mm")]
    pub converge_tol_rx_mm: f64,
    /// Eq. 5: |t21 − t22|, degrees.
    #[serde(default = "default_tol_rz_deg")]
    pub converge_tol_rz_deg: f64,
    /// A sheet is loaded when its d is this far above `sensor.depression_rest_mm`, mm.
    #[serde(default = "default_load_margin_mm")]
    pub load_margin_mm: f64,
    /// Consecutive cycles all of the above must hold.
    pub converge_cycles: u32,
    /// Tilt the feedback may build up about hand x (Eq. 4), degrees: how far one tip can be
    /// lowered into a gap beside the other (half the opening × sin of this).
    #[serde(default = "default_max_tilt_deg")]
    pub max_tilt_deg: f64,
    /// Give up the descent after this long (simulated or real seconds).
    pub feedback_timeout_s: f64,
    /// Start height of the descent above the bin floor, mm.
    pub approach_height_mm: f64,
    /// A retry's blind descent starts this far above the highest contact of the task so far
    /// (never above `approach_height_mm`), mm; absent, every descent starts at the approach
    /// height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retry_clearance_mm: Option<f64>,
}

/// Closing, grasp detection (Eq. 6) and lifting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSection {
    /// Eq. 6: grasped when √(t11² + d1² + t12² + d2²) exceeds this.
    pub l2_threshold: f64,
    /// Which of the two Eq. 6 checks must fire (paper §III-D: either).
    #[serde(default)]
    pub rule: GraspRule,
    /// Jaw opening during the descent, mm between fingertips.
    pub open_width_mm: f64,
    /// Gripper force limit while closing, N.
    pub close_force_n: f64,
    /// Jaw closing speed, mm/s.
    pub close_speed_mm_s: f64,
    /// Lift after closing, mm.
    pub lift_mm: f64,
    /// Speed of the lift after check 1, mm/s.
    pub lift_speed_mm_s: f64,
    /// Short lift after closing that takes the tips clear of the pile before check 1, mm …
    #[serde(default = "default_check_lift_mm")]
    pub check_lift_mm: f64,
    /// … at this speed, mm/s (the rest of the lift runs at `lift_speed_mm_s`).
    #[serde(default = "default_check_lift_speed_mm_s")]
    pub check_lift_speed_mm_s: f64,
    /// Only this first part of the check lift runs at `check_lift_speed_mm_s`, the rest of it at
    /// `lift_speed_mm_s`, mm (absent: all of it slow).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check_lift_slow_mm: Option<f64>,
    /// A rise of d1 + d2 during the close by more than this means the tip edges ride up over a
    /// bolt: reopen and seat again at once, mm.
    #[serde(default = "default_ride_margin_mm")]
    pub ride_margin_mm: f64,
    /// Longest the close waits, in all, for a fingertip that slid off the pile to find it again;
    /// after that it closes on regardless, s (absent: until the close's time limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub close_pause_s: Option<f64>,
    /// Jaw opening speed (reopen, release), mm/s.
    #[serde(default = "default_open_speed_mm_s")]
    pub open_speed_mm_s: f64,
    /// Speed of every move that measures nothing: transits, approach, transport, drop-back, mm/s.
    #[serde(default = "default_travel_speed_mm_s")]
    pub travel_speed_mm_s: f64,
    /// Ramps of the approach to each attempt, when the jaws are open and carry nothing, mm/s²
    /// (absent: the move-and-stop's ramps, as every move that may carry a bolt keeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub empty_accel_mm_s2: Option<f64>,
    /// Jaws wider than this at the checks hold more than one bolt: drop back and retry, mm
    /// (absent: no width check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_grip_width_mm: Option<f64>,
    /// After a close on air, spread the shut tips to this width with Eqs. 1–5 running and close
    /// once more: tips that met above a lower bolt come down on either side of it, mm (absent:
    /// a close on air ends the attempt).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straddle_width_mm: Option<f64>,
    /// Jaws that shut on the check lift go back down to where they closed, spread to
    /// `straddle_width_mm` and close once more, once per attempt: what slid out of the tips lies
    /// there (needs `straddle_width_mm`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub straddle_after_lift_shut: bool,
    /// Sheets that carry more than this many bolts' weight at check 2 hold more than one: drop
    /// back and retry (absent: no weighing). The held weight stretches the two `d` springs, so
    /// d1 + d2 falls below twice the rest reading by `object.mass_g` · g / `d_stiffness` per bolt.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_load_bolts: Option<f64>,
    /// How the jaws close on a grasp: "force" closes until the squeeze reaches `close_force_n`
    /// (HandMoveH); "width" drives them to `grip_width_mm` (HandMoveA) and the sheets'
    /// restoring torque sets the squeeze, as a COBOTTA gripper that cannot push under 6 N must
    /// (absent: force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grip_mode: Option<GripMode>,
    /// Jaw width a width-mode close drives to, mm between fingertips (needs `grip_mode = "width"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grip_width_mm: Option<f64>,
}

/// The gripper mode of a grasp close (`grasp.grip_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GripMode {
    /// Close until the squeeze reaches `close_force_n`.
    #[default]
    Force,
    /// Close to `grip_width_mm`; the sheets set the squeeze.
    Width,
}

impl GraspSection {
    /// The width a width-mode close drives to; `None` in force mode.
    pub fn width_grip(&self) -> Option<f64> {
        match self.grip_mode.unwrap_or_default() {
            GripMode::Force => None,
            GripMode::Width => self.grip_width_mm,
        }
    }
}

// Defaults of the keys added after the first profiles were written, so older profiles (and the
// resolved profiles inside older campaign records) still load. The shipped profiles set each.
fn default_max_tilt_deg() -> f64 {
    12.0
}
fn default_tol_dx_deg() -> f64 {
    1.0
}
fn default_tol_dy_deg() -> f64 {
    1.0
}
fn default_tol_rx_mm() -> f64 {
    0.3
}
fn default_tol_rz_deg() -> f64 {
    1.0
}
fn default_load_margin_mm() -> f64 {
    0.05
}
fn default_check_lift_mm() -> f64 {
    4.0
}
fn default_check_lift_speed_mm_s() -> f64 {
    15.0
}
fn default_ride_margin_mm() -> f64 {
    0.3
}
fn default_open_speed_mm_s() -> f64 {
    60.0
}
fn default_travel_speed_mm_s() -> f64 {
    200.0
}

/// How the two grasp checks (right after closing, right before the move) combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspRule {
    /// Grasped if either check fires — the paper's rule.
    #[default]
    Either,
    /// Only the check before the move counts: the fingers are lifted clear of the pile, so
    /// pile contact cannot pass for a grasp.
    BeforeMove,
}

/// A hand axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Hand x, orthogonal to the grasp (the paper's).
    X,
    /// Hand y, the grasp direction.
    Y,
}

/// The "move and stop" excitation for count estimation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveStopSection {
    /// Cruise speed of the move, mm/s (paper §IV: 240).
    pub speed_mm_s: f64,
    /// Length of the move, mm (paper §IV: 100).
    pub distance_mm: f64,
    /// Acceleration and deceleration of the move's ramps, mm/s².
    pub accel_mm_s2: f64,
    /// Hand axis of the move (the paper's x, orthogonal to the grasp).
    pub axis: Axis,
    /// Quiet time held before the move starts, s.
    pub pre_s: f64,
    /// Length of the recorded window from the start of the move, s.
    pub window_s: f64,
}

/// The window applied to a trace before its FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    /// Hann window.
    Hann,
    /// No window (rectangular).
    Rect,
}

/// Count estimator: FFT band features and RBF SVM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSection {
    /// Frequency band of the spectrum features [low, high], Hz (paper: 2–20).
    #[serde(deserialize_with = "exact")]
    pub band_hz: [f64; 2],
    /// Channel names among t11, t12, t21, t22, d1, d2.
    pub channels: Vec<String>,
    /// Window applied before the FFT.
    pub window: Window,
    /// SVM regularisation C.
    pub c: f64,
    /// RBF kernel gamma, per standardised feature.
    pub gamma: f64,
    /// Share of the staged samples trained on; the rest is the test split.
    pub train_fraction: f64,
    /// Folds of the cross-validation `ffpick train` reports.
    pub cv_folds: u32,
    /// Seed of the train/test split.
    pub split_seed: u64,
    /// Trained model file used by the pipeline.
    pub model: String,
    /// Dataset folder under recordings/datasets/.
    pub dataset: String,
    /// Repeat the move-and-stop once when the estimate is unsure — the one-vs-one votes split
    /// 1-1-1, or a pairwise decision value of the winning class is within `remeasure_margin` of
    /// 0 — and decide on the mean decision values of both. Off when absent.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub remeasure: bool,
    /// |decision value| under which the winner is unsure (default 0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remeasure_margin: Option<f64>,
    /// A move-and-stop whose every pairwise machine moved less than this from its offset −ρ is
    /// unlike anything trained on (the offsets alone vote "1"): drop it back instead of
    /// believing the count. Off when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_evidence: Option<f64>,
}

/// Default `estimator.remeasure_margin`: a quarter of the ±1 margin an RBF SVM puts its
/// support vectors on (an assumption, to be tuned on picked samples).
pub const REMEASURE_MARGIN: f64 = 0.25;

impl EstimatorSection {
    /// The margin under which a remeasure is asked for, `None` when remeasuring is off.
    pub fn remeasure_margin(&self) -> Option<f64> {
        self.remeasure
            .then(|| self.remeasure_margin.unwrap_or(REMEASURE_MARGIN))
    }
}

/// Which rig a profile drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RigKind {
    /// The rapier3d physics simulation.
    Sim,
    /// A DENSO COBOTTA over b-CAP with two TK-01 sensors over serial.
    Cobotta,
}

impl RigKind {
    /// The name profiles and sample files spell it with.
    pub fn name(self) -> &'static str {
        match self {
            RigKind::Sim => "sim",
            RigKind::Cobotta => "cobotta",
        }
    }
}

/// The rig the pipeline drives and the two bins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSection {
    /// Which rig drives the pipeline: the rapier3d simulation or a DENSO COBOTTA.
    pub kind: RigKind,
    /// The bin picked from (known position and size, paper §III-B).
    pub bin: BinSection,
    /// The bin one bolt is placed into.
    pub output_bin: BinSection,
    /// The simulated world; also backs the virtual COBOTTA of a cobotta profile.
    pub sim: Option<SimRigSection>,
    /// The real arm and sensors (needed when `kind = "cobotta"`).
    pub cobotta: Option<CobottaRigSection>,
}

/// A rectangular bin: floor centre in the robot base frame and inner size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BinSection {
    /// Centre of the bin's floor in the robot base frame [x, y, z], mm.
    #[serde(deserialize_with = "exact")]
    pub center_mm: [f64; 3],
    /// Inner size [x, y, z (wall height)], mm.
    #[serde(deserialize_with = "exact")]
    pub size_mm: [f64; 3],
    /// Rotation of the bin about base z, degrees.
    pub yaw_deg: f64,
}

/// The simulated world (rapier3d, millimetres); optional section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimRigSection {
    /// Seed the pile is dropped and settled from (`ffpick campaign --pile K` overrides it).
    pub seed: u64,
    /// Number of bolts in the pick bin.
    pub bolts: u32,
    /// Physics step, ms: one step per sensor sample.
    pub dt_ms: f64,
    /// Solver substeps per physics step.
    pub substeps: u32,
    /// Angular damping on bolts, a stand-in for rolling resistance that rapier lacks.
    pub bolt_angular_damping: f64,
    /// The simulated sensors' own rest offsets, added to every reading: a world parameter (the
    /// virtual COBOTTA's sensors mounted off true), which the client's `sensor.tare` measures
    /// and subtracts (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_offsets: Option<SensorOffsets>,
}

/// The COBOTTA and its two TK-01 sensors; optional section, needed by `kind = "cobotta"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CobottaRigSection {
    /// b-CAP server, host:port.
    pub bcap_addr: String,
    /// Controller host name or address, for messages and the doctor.
    pub controller_host: String,
    /// One serial port per finger (finger 1, finger 2).
    #[serde(deserialize_with = "exact")]
    pub sensor_ports: [String; 2],
    /// Serial speed of the TK-01 ports, baud.
    pub baud: u32,
    /// Frame format of the TK-01 stream: "csv" = one ASCII line `t1,t2,d` per sample.
    pub frame: String,
    /// The controller's external speed override, `ExtSpeed` [speed, accel, decel] in % (1–100),
    /// sent once at connect. It scales the controller's own moves (`Robot_Move`); ffpick moves in
    /// slave mode, whose set-points it does not scale: to slow every pick and move-and-stop use a
    /// dry run (`--dry-run PCT`).
    #[serde(deserialize_with = "exact")]
    pub ext_speed_pct: [f64; 3],
    /// b-CAP reply timeout, ms: the longest silence the client waits for an answer.
    pub timeout_ms: u64,
    /// Keep-alives (S_EXECUTING) extend a call's reply deadline, but never past this long after
    /// the request, ms.
    #[serde(default = "default_keepalive_cap_ms")]
    pub keepalive_cap_ms: u64,
}

fn default_keepalive_cap_ms() -> u64 {
    5000
}

/// Limits enforced on every rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetySection {
    /// Lower corner of the box every commanded pose must stay in [x, y, z], base frame, mm.
    #[serde(deserialize_with = "exact")]
    pub workspace_min_mm: [f64; 3],
    /// Upper corner of that box, mm.
    #[serde(deserialize_with = "exact")]
    pub workspace_max_mm: [f64; 3],
    /// Highest hand speed, mm/s (at most 250, the ISO 10218-1 reduced speed).
    pub max_speed_mm_s: f64,
    /// Highest hand acceleration, mm/s².
    pub max_accel_mm_s2: f64,
    /// No fresh sensor sample for longer than this while moving ⇒ halt.
    pub watchdog_ms: f64,
}

/// What `ffpick campaign` runs unless its flags say otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSection {
    /// Tasks per campaign (`ffpick campaign --trials` overrides it).
    pub trials: u32,
    /// Paper Table II's two conditions: 5-DoF only (false) or 5-DoF + estimation (true).
    pub estimation: bool,
    /// Campaign seed: it draws the start points and the sensor noise (`--seed` overrides it).
    pub seed: u64,
    /// Picks attempted per task before it is given up.
    pub max_attempts: u32,
    /// Time budget per task, s.
    pub task_budget_s: f64,
}

/// The technician's moves (`ffpick move`, `ffpick teach`): jog, retract, home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSection {
    /// Speed of every jog, retract, home and teach move, mm/s (at most 25).
    #[serde(default = "default_jog_speed_mm_s")]
    pub jog_speed_mm_s: f64,
    /// The taught home pose's hand position in the base frame, mm (absent: over the pick bin's
    /// centre, `control.approach_height_mm` above its rim).
    #[serde(default, deserialize_with = "exact_opt")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub home_mm: Option<[f64; 3]>,
    /// The hand's yaw at home, degrees (absent: the pick bin's `yaw_deg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_rz_deg: Option<f64>,
    /// Set by a dry run (`--dry-run PCT`): every move of this profile runs at this % of its
    /// speed, the move-and-stop's too, so its records are rehearsals, not measurements.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dry_run_pct: Option<f64>,
}

impl Default for CellSection {
    fn default() -> CellSection {
        CellSection {
            jog_speed_mm_s: default_jog_speed_mm_s(),
            home_mm: None,
            home_rz_deg: None,
            dry_run_pct: None,
        }
    }
}

fn default_jog_speed_mm_s() -> f64 {
    10.0
}
