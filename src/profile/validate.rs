//! Second step of profile loading: range checks with messages that name file, key and value.

use super::Profile;
use super::error::ProfileError;
use super::raw::*;
use std::path::Path;

/// Collects the first failing rule.
struct Checker<'a> {
    file: &'a Path,
    error: Option<ProfileError>,
}

impl Checker<'_> {
    fn fail(&mut self, key: &str, value: impl std::fmt::Display, rule: impl Into<String>) {
        if self.error.is_none() {
            self.error = Some(ProfileError::Invalid {
                file: self.file.display().to_string(),
                key: key.to_string(),
                value: value.to_string(),
                rule: rule.into(),
            });
        }
    }
    fn finite(&mut self, key: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.fail(key, v, "must be a finite number");
            return false;
        }
        true
    }
    fn positive(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v <= 0.0 {
            self.fail(key, fmt_f(v), "must be > 0");
        }
    }
    fn non_negative(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v < 0.0 {
            self.fail(key, fmt_f(v), "must be >= 0");
        }
    }
    /// `key` (= `v`) must be larger than `other_key` (= `other`).
    fn larger(&mut self, key: &str, v: f64, other_key: &str, other: f64) {
        if v <= other {
            self.fail(key, fmt_f(v), format!("must be larger than {other_key}"));
        }
    }
    fn within(&mut self, key: &str, v: f64, lo: f64, hi: f64) {
        if self.finite(key, v) && !(lo..=hi).contains(&v) {
            self.fail(key, fmt_f(v), format!("must be within {lo}..={hi}"));
        }
    }
    fn count(&mut self, key: &str, v: u64, lo: u64, hi: u64) {
        if !(lo..=hi).contains(&v) {
            self.fail(key, v, format!("must be within {lo}..={hi}"));
        }
    }
    fn bin(&mut self, key: &str, b: &BinSection) {
        for (i, v) in b.center_mm.iter().enumerate() {
            self.finite(&format!("{key}.center_mm[{i}]"), *v);
        }
        for (i, v) in b.size_mm.iter().enumerate() {
            self.positive(&format!("{key}.size_mm[{i}]"), *v);
        }
        self.within(&format!("{key}.yaw_deg"), b.yaw_deg, -180.0, 180.0);
    }
}

/// Debug-format floats so `-3.0` stays `-3.0` in messages.
fn fmt_f(v: f64) -> String {
    format!("{v:?}")
}

/// The box every workspace corner must lie in, base frame, mm: x and y within the COBOTTA's
/// 342.5 mm reach from the J1 axis, z from below the base plate (bins sit on the table) to the
/// reach above the shoulder. A looser box cannot be reached, so it cannot be a real limit.
pub const REACH_BOX_MM: ([f64; 3], [f64; 3]) = ([-342.5, -342.5, -100.0], [342.5, 342.5, 520.0]);
/// ISO 10218-1's reduced speed for collaborative operation, mm/s: the guard never forwards a
/// faster set-point.
pub const COLLABORATIVE_SPEED_MM_S: f64 = 250.0;
/// Fastest jog, retract or home move a technician beside the arm gets, mm/s.
pub const MAX_JOG_SPEED_MM_S: f64 = 25.0;
/// About 1 g: more than the arm can follow with a payload, so a higher limit limits nothing.
pub const MAX_ACCEL_MM_S2: f64 = 10_000.0;
/// The sensor watchdog's longest allowed gap: at the collaborative speed the hand runs 12.5 mm
/// blind in 50 ms.
pub const WATCHDOG_MAX_MS: f64 = 50.0;
/// The longest b-CAP reply timeout: a stalled controller must be noticed (and the arm halted)
/// within about a second.
pub const BCAP_TIMEOUT_MAX_MS: u64 = 1000;
/// Keep-alives never stretch one call past this.
pub const BCAP_KEEPALIVE_CAP_MAX_MS: u64 = 60_000;

pub const CHANNEL_NAMES: [&str; 6] = ["t11", "t12", "t21", "t22", "d1", "d2"];

impl RawProfile {
    /// Check every value; the first failing rule is reported.
    pub fn validate(self, file: &Path) -> Result<Profile, ProfileError> {
        let mut c = Checker { file, error: None };
        let o = &self.object;
        if o.name.trim().is_empty() {
            c.fail("object.name", "\"\"", "must not be empty");
        }
        c.positive("object.screw_diameter_mm", o.screw_diameter_mm);
        c.positive("object.head_diameter_mm", o.head_diameter_mm);
        c.larger(
            "object.head_diameter_mm",
            o.head_diameter_mm,
            "object.screw_diameter_mm",
            o.screw_diameter_mm,
        );
        c.positive("object.head_height_mm", o.head_height_mm);
        c.positive("object.length_mm", o.length_mm);
        c.within("object.mass_g", o.mass_g, 0.01, 1000.0);
        c.within("object.friction", o.friction, 0.0, 2.0);

        let f = &self.finger;
        c.within("finger.sheet_thickness_mm", f.sheet_thickness_mm, 0.1, 20.0);
        for (i, v) in f.tip_size_mm.iter().enumerate() {
            c.positive(&format!("finger.tip_size_mm[{i}]"), *v);
        }
        c.positive("finger.tip_mass_g", f.tip_mass_g);
        c.positive("finger.tip_hang_mm", f.tip_hang_mm);
        c.within("finger.tip_friction", f.tip_friction, 0.0, 2.0);
        for (name, s) in [("bar", &f.bar), ("cross", &f.cross)] {
            c.positive(
                &format!("finger.{name}.t1_stiffness_nm_per_rad"),
                s.t1_stiffness_nm_per_rad,
            );
            c.non_negative(
                &format!("finger.{name}.t1_damping_nms_per_rad"),
                s.t1_damping_nms_per_rad,
            );
            c.positive(
                &format!("finger.{name}.t2_stiffness_nm_per_rad"),
                s.t2_stiffness_nm_per_rad,
            );
            c.non_negative(
                &format!("finger.{name}.t2_damping_nms_per_rad"),
                s.t2_damping_nms_per_rad,
            );
            c.positive(
                &format!("finger.{name}.d_stiffness_n_per_m"),
                s.d_stiffness_n_per_m,
            );
            c.non_negative(
                &format!("finger.{name}.d_damping_ns_per_m"),
                s.d_damping_ns_per_m,
            );
        }

        let s = &self.sensor;
        c.within("sensor.period_ms", s.period_ms, 0.5, 100.0);
        c.positive("sensor.tilt_range_deg", s.tilt_range_deg);
        c.positive("sensor.tilt_step_deg", s.tilt_step_deg);
        c.non_negative("sensor.depression_min_mm", s.depression_min_mm);
        c.positive("sensor.depression_step_mm", s.depression_step_mm);
        c.larger(
            "sensor.depression_max_mm",
            s.depression_max_mm,
            "sensor.depression_min_mm",
            s.depression_min_mm,
        );
        c.within(
            "sensor.depression_rest_mm",
            s.depression_rest_mm,
            s.depression_min_mm,
            s.depression_max_mm,
        );
        c.non_negative("sensor.tilt_noise_deg", s.tilt_noise_deg);
        c.non_negative("sensor.depression_noise_mm", s.depression_noise_mm);

        let k = &self.control;
        c.positive("control.kx", k.kx);
        c.positive("control.ky", k.ky);
        c.within("control.kyd", k.kyd, 0.0, 5.0);
        c.positive("control.kz", k.kz);
        c.positive("control.krx", k.krx);
        c.positive("control.krz", k.krz);
        c.within(
            "control.d_ref_mm",
            k.d_ref_mm,
            0.0,
            2.0 * s.depression_max_mm,
        );
        c.positive("control.max_step_mm", k.max_step_mm);
        c.positive("control.max_step_deg", k.max_step_deg);
        c.within(
            "control.approach_speed_mm_s",
            k.approach_speed_mm_s,
            0.1,
            250.0,
        );
        c.positive("control.converge_tol_mm", k.converge_tol_mm);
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
        c.within(
            "control.load_margin_mm",
            k.load_margin_mm,
            0.0,
            s.depression_max_mm - s.depression_rest_mm,
        );
        c.count(
            "control.converge_cycles",
            k.converge_cycles as u64,
            1,
            10_000,
        );
        c.positive("control.feedback_timeout_s", k.feedback_timeout_s);
        c.within("control.max_tilt_deg", k.max_tilt_deg, 0.0, 45.0);
        c.positive("control.approach_height_mm", k.approach_height_mm);
        if let Some(r) = k.retry_clearance_mm {
            c.positive("control.retry_clearance_mm", r);
        }

        let g = &self.grasp;
        c.positive("grasp.l2_threshold", g.l2_threshold);
        c.within("grasp.open_width_mm", g.open_width_mm, 0.0, 30.0);
        c.within("grasp.close_force_n", g.close_force_n, 0.01, 20.0);
        c.positive("grasp.close_speed_mm_s", g.close_speed_mm_s);
        c.positive("grasp.lift_mm", g.lift_mm);
        c.positive("grasp.lift_speed_mm_s", g.lift_speed_mm_s);
        c.within("grasp.check_lift_mm", g.check_lift_mm, 0.5, g.lift_mm);
        c.positive("grasp.check_lift_speed_mm_s", g.check_lift_speed_mm_s);
        if let Some(slow) = g.check_lift_slow_mm {
            c.within("grasp.check_lift_slow_mm", slow, 0.5, g.check_lift_mm);
        }
        c.within("grasp.ride_margin_mm", g.ride_margin_mm, 0.01, 4.0);
        if let Some(t) = g.close_pause_s {
            c.within("grasp.close_pause_s", t, 0.0, 10.0);
        }
        c.positive("grasp.open_speed_mm_s", g.open_speed_mm_s);
        c.positive("grasp.travel_speed_mm_s", g.travel_speed_mm_s);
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

        let m = &self.move_stop;
        c.within("move_stop.speed_mm_s", m.speed_mm_s, 1.0, 1000.0);
        c.positive("move_stop.distance_mm", m.distance_mm);
        c.positive("move_stop.accel_mm_s2", m.accel_mm_s2);
        c.non_negative("move_stop.pre_s", m.pre_s);
        c.within("move_stop.window_s", m.window_s, 0.1, 10.0);
        let move_s =
            crate::trapezoid::Trapezoid::new(m.distance_mm, m.speed_mm_s, m.accel_mm_s2).duration();
        if m.window_s < move_s {
            c.fail(
                "move_stop.window_s",
                fmt_f(m.window_s),
                format!(
                    "must cover the whole move ({move_s:.3} s) so the stop's ringing is recorded"
                ),
            );
        }

        let e = &self.estimator;
        let nyquist = 500.0 / s.period_ms;
        c.non_negative("estimator.band_hz[0]", e.band_hz[0]);
        if c.finite("estimator.band_hz[1]", e.band_hz[1])
            && (e.band_hz[1] <= e.band_hz[0] || e.band_hz[1] > nyquist)
        {
            c.fail(
                "estimator.band_hz[1]",
                fmt_f(e.band_hz[1]),
                format!("must be above band_hz[0] and at most the Nyquist rate {nyquist} Hz"),
            );
        }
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
        c.positive("estimator.c", e.c);
        if let Some(m) = e.min_evidence {
            c.within("estimator.min_evidence", m, 1e-6, 10.0);
        }
        if let Some(m) = e.remeasure_margin {
            c.positive("estimator.remeasure_margin", m);
        }
        c.positive("estimator.gamma", e.gamma);
        c.within("estimator.train_fraction", e.train_fraction, 0.1, 0.95);
        c.count("estimator.cv_folds", e.cv_folds as u64, 2, 20);
        if e.model.trim().is_empty() {
            c.fail("estimator.model", "\"\"", "must be a file path");
        }
        if e.dataset.trim().is_empty() || e.dataset.contains('/') {
            c.fail(
                "estimator.dataset",
                format!("{:?}", e.dataset),
                "must be a plain folder name",
            );
        }

        let r = &self.rig;
        c.bin("rig.bin", &r.bin);
        c.bin("rig.output_bin", &r.output_bin);
        if let Some(sim) = &r.sim {
            c.count("rig.sim.bolts", sim.bolts as u64, 0, 1000);
            c.within("rig.sim.dt_ms", sim.dt_ms, 0.1, 5.0);
            c.count("rig.sim.substeps", sim.substeps as u64, 1, 64);
            c.non_negative("rig.sim.bolt_angular_damping", sim.bolt_angular_damping);
        }
        match r.kind {
            RigKind::Sim => {
                if r.sim.is_none() {
                    c.fail(
                        "rig.sim",
                        "missing",
                        "rig.kind = \"sim\" needs a [rig.sim] table",
                    );
                }
            }
            RigKind::Cobotta => match &r.cobotta {
                None => c.fail(
                    "rig.cobotta",
                    "missing",
                    "rig.kind = \"cobotta\" needs a [rig.cobotta] table",
                ),
                Some(cb) => {
                    if cb.bcap_addr.parse::<std::net::SocketAddr>().is_err()
                        && !cb.bcap_addr.contains(':')
                    {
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
            },
        }

        let sf = &self.safety;
        for i in 0..3 {
            let (lo, hi) = (REACH_BOX_MM.0[i], REACH_BOX_MM.1[i]);
            c.within(
                &format!("safety.workspace_min_mm[{i}]"),
                sf.workspace_min_mm[i],
                lo,
                hi,
            );
            c.within(
                &format!("safety.workspace_max_mm[{i}]"),
                sf.workspace_max_mm[i],
                lo,
                hi,
            );
            c.larger(
                &format!("safety.workspace_max_mm[{i}]"),
                sf.workspace_max_mm[i],
                "safety.workspace_min_mm",
                sf.workspace_min_mm[i],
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
        c.within(
            "safety.watchdog_ms",
            sf.watchdog_ms,
            2.0 * s.period_ms,
            WATCHDOG_MAX_MS,
        );
        if m.speed_mm_s > sf.max_speed_mm_s {
            c.fail(
                "move_stop.speed_mm_s",
                fmt_f(m.speed_mm_s),
                "must not exceed safety.max_speed_mm_s",
            );
        }
        if g.travel_speed_mm_s > sf.max_speed_mm_s {
            c.fail(
                "grasp.travel_speed_mm_s",
                fmt_f(g.travel_speed_mm_s),
                "must not exceed safety.max_speed_mm_s",
            );
        }
        if let Some(a) = g.empty_accel_mm_s2.filter(|&a| a > sf.max_accel_mm_s2) {
            c.fail(
                "grasp.empty_accel_mm_s2",
                fmt_f(a),
                "must not exceed safety.max_accel_mm_s2",
            );
        }

        if let Some(cell) = &self.cell {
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

        let cp = &self.campaign;
        c.count("campaign.trials", cp.trials as u64, 1, 1_000_000);
        c.count("campaign.max_attempts", cp.max_attempts as u64, 1, 100);
        c.positive("campaign.task_budget_s", cp.task_budget_s);

        match c.error {
            Some(e) => Err(e),
            None => Ok(Profile::from_checked(self, file.to_path_buf())),
        }
    }
}
