//! The motion sections: the 5-DoF control, the grasp and the move-and-stop, each on its own.

use super::checker::{Checker, fmt_f};
use super::limits::*;
use crate::profile::raw::{ControlSection, GraspSection, GripMode, MoveStopSection};

/// The gains and the grasp threshold have no physical bound of their own: an unusual one is
/// asked about where it is set (the TUI's soft range), not refused.
pub(super) fn check_control(c: &mut Checker<'_>, k: &ControlSection) {
    c.positive("control.kx", k.kx);
    c.positive("control.ky", k.ky);
    c.within("control.kyd", k.kyd, 0.0, 5.0);
    c.positive("control.kz", k.kz);
    c.positive("control.krx", k.krx);
    c.positive("control.krz", k.krz);
    c.positive_max("control.max_step_mm", k.max_step_mm, MOVE_MAX_MM);
    c.positive_max("control.max_step_deg", k.max_step_deg, STEP_MAX_DEG);
    c.within(
        "control.approach_speed_mm_s",
        k.approach_speed_mm_s,
        0.1,
        250.0,
    );
    c.positive_max("control.converge_tol_mm", k.converge_tol_mm, MOVE_MAX_MM);
    c.within(
        "control.converge_tol_dx_deg",
        k.converge_tol_dx_deg,
        0.01,
        8.0,
    );
    c.within(
        "control.converge_tol_dy_deg",
        k.converge_tol_dy_deg,
        0.01,
        8.0,
    );
    c.within(
        "control.converge_tol_rx_mm",
        k.converge_tol_rx_mm,
        0.001,
        2.0,
    );
    c.within(
        "control.converge_tol_rz_deg",
        k.converge_tol_rz_deg,
        0.01,
        8.0,
    );
    c.count(
        "control.converge_cycles",
        k.converge_cycles as u64,
        1,
        10_000,
    );
    c.positive_max(
        "control.feedback_timeout_s",
        k.feedback_timeout_s,
        TIMEOUT_MAX_S,
    );
    c.within("control.max_tilt_deg", k.max_tilt_deg, 0.0, 45.0);
    c.positive_max(
        "control.approach_height_mm",
        k.approach_height_mm,
        MOVE_MAX_MM,
    );
    if let Some(r) = k.retry_clearance_mm {
        c.positive_max("control.retry_clearance_mm", r, MOVE_MAX_MM);
    }
}

pub(super) fn check_grasp(c: &mut Checker<'_>, g: &GraspSection) {
    c.positive("grasp.l2_threshold", g.l2_threshold);
    c.within("grasp.open_width_mm", g.open_width_mm, 0.0, 30.0);
    c.within("grasp.close_force_n", g.close_force_n, 0.01, 20.0);
    c.positive_max("grasp.close_speed_mm_s", g.close_speed_mm_s, SPEED_MAX_MM_S);
    c.positive_max("grasp.lift_mm", g.lift_mm, MOVE_MAX_MM);
    c.positive_max("grasp.lift_speed_mm_s", g.lift_speed_mm_s, SPEED_MAX_MM_S);
    c.within("grasp.check_lift_mm", g.check_lift_mm, 0.5, g.lift_mm);
    c.positive_max(
        "grasp.check_lift_speed_mm_s",
        g.check_lift_speed_mm_s,
        SPEED_MAX_MM_S,
    );
    if let Some(slow) = g.check_lift_slow_mm {
        c.within("grasp.check_lift_slow_mm", slow, 0.5, g.check_lift_mm);
    }
    c.within("grasp.ride_margin_mm", g.ride_margin_mm, 0.01, 4.0);
    if let Some(t) = g.close_pause_s {
        c.within("grasp.close_pause_s", t, 0.0, 10.0);
    }
    c.positive_max("grasp.open_speed_mm_s", g.open_speed_mm_s, SPEED_MAX_MM_S);
    c.positive_max(
        "grasp.travel_speed_mm_s",
        g.travel_speed_mm_s,
        SPEED_MAX_MM_S,
    );
    if let Some(a) = g.empty_accel_mm_s2 {
        c.positive("grasp.empty_accel_mm_s2", a);
    }
    if let Some(w) = g.max_grip_width_mm {
        c.within("grasp.max_grip_width_mm", w, 0.1, g.open_width_mm);
    }
    if let Some(w) = g.straddle_width_mm {
        c.within("grasp.straddle_width_mm", w, 0.5, g.open_width_mm);
    }
    if g.straddle_after_lift_shut && g.straddle_width_mm.is_none() {
        c.fail(
            "grasp.straddle_after_lift_shut",
            "true",
            "needs grasp.straddle_width_mm, the width the tips spread to",
        );
    }
    if let Some(n) = g.max_load_bolts {
        // Over 1 so that one bolt passes, at most 2 so that two do not.
        c.within("grasp.max_load_bolts", n, 1.1, 2.0);
    }
    if let Some(w) = g.grip_width_mm {
        c.within("grasp.grip_width_mm", w, 0.0, g.open_width_mm);
    }
    if g.grip_mode == Some(GripMode::Width) && g.grip_width_mm.is_none() {
        c.fail(
            "grasp.grip_mode",
            "\"width\"",
            "needs grasp.grip_width_mm, the width the jaws close to",
        );
    }
}

pub(super) fn check_move_stop(c: &mut Checker<'_>, m: &MoveStopSection) {
    c.within("move_stop.speed_mm_s", m.speed_mm_s, 1.0, 1000.0);
    c.positive_max("move_stop.distance_mm", m.distance_mm, MOVE_MAX_MM);
    c.positive("move_stop.accel_mm_s2", m.accel_mm_s2);
    c.non_negative_max("move_stop.pre_s", m.pre_s, 10.0);
    c.within("move_stop.window_s", m.window_s, 0.1, 10.0);
    if c.error.is_some() {
        return; // the move's duration needs sane numbers
    }
    let move_s =
        crate::trapezoid::Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2).duration();
    if m.window_s < move_s {
        c.fail(
            "move_stop.window_s",
            fmt_f(m.window_s),
            format!("must cover the whole move ({move_s:.3} s) so the stop's ringing is recorded"),
        );
    }
}
