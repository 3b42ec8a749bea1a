//! Plausibility bounds: the largest value each kind of quantity may have in a profile. They are
//! far outside any cell this program drives (a COBOTTA picking small bolts) yet small enough
//! that a typo such as `1e308` is refused at `check` time instead of running a task for ever or
//! planning a move to the moon. `docs/files.md` lists them.

/// A bolt or tip dimension, mm (an M24 bolt is 24 mm across, 200 mm long at most here).
pub const PART_MAX_MM: f64 = 200.0;
/// A part's mass, g.
pub const MASS_MAX_G: f64 = 1000.0;
/// A compliant sheet's rotational stiffness, N·m/rad (the shipped ones are 0.005–0.25).
pub const ROT_STIFFNESS_MAX: f64 = 100.0;
/// A rotational damping, N·m·s/rad.
pub const ROT_DAMPING_MAX: f64 = 10.0;
/// A linear stiffness, N/m (the shipped ones are 160–700).
pub const LIN_STIFFNESS_MAX: f64 = 1e6;
/// A linear damping, N·s/m.
pub const LIN_DAMPING_MAX: f64 = 1e4;
/// A sensor tilt range, degrees (the TK-01 reads ±4°).
pub const TILT_RANGE_MAX_DEG: f64 = 90.0;
/// A sensor depression range or noise, mm.
pub const DEPRESSION_MAX_MM: f64 = 50.0;
/// A step, tolerance, height or distance of a move, mm: the COBOTTA's reach.
pub const MOVE_MAX_MM: f64 = 500.0;
/// An angular step, degrees.
pub const STEP_MAX_DEG: f64 = 45.0;
/// A gripper or hand speed, mm/s (the arm's own limit is `safety.max_speed_mm_s`).
pub const SPEED_MAX_MM_S: f64 = 1000.0;
/// A feedback or close timeout, s: a stuck phase must end within minutes, not never.
pub const TIMEOUT_MAX_S: f64 = 600.0;
/// A task's time budget, s (one hour).
pub const TASK_BUDGET_MAX_S: f64 = 3600.0;
/// A bin's size along one axis, mm.
pub const BIN_SIZE_MAX_MM: f64 = 685.0;
/// SVM hyper-parameters C and gamma.
pub const SVM_PARAM_MAX: f64 = 1e6;
/// The angular damping of simulated bolts.
pub const SIM_DAMPING_MAX: f64 = 100.0;
/// A path to a model file, bytes.
pub const PATH_MAX_BYTES: usize = 4096;
