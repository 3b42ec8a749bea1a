//! The physical sections: the object, the finger and the sensor, each checked on its own.

use super::checker::Checker;
use super::limits::*;
use crate::profile::raw::{FingerSection, ObjectSection, SensorSection};

pub(super) fn check_object(c: &mut Checker<'_>, o: &ObjectSection) {
    if o.name.trim().is_empty() {
        c.fail("object.name", "\"\"", "must not be empty");
    }
    c.positive_max("object.screw_diameter_mm", o.screw_diameter_mm, PART_MAX_MM);
    c.positive_max("object.head_diameter_mm", o.head_diameter_mm, PART_MAX_MM);
    c.larger(
        "object.head_diameter_mm",
        o.head_diameter_mm,
        "object.screw_diameter_mm",
        o.screw_diameter_mm,
    );
    c.positive_max("object.head_height_mm", o.head_height_mm, PART_MAX_MM);
    c.positive_max("object.length_mm", o.length_mm, PART_MAX_MM);
    c.within("object.mass_g", o.mass_g, 0.01, MASS_MAX_G);
    c.within("object.friction", o.friction, 0.0, 2.0);
}

pub(super) fn check_finger(c: &mut Checker<'_>, f: &FingerSection) {
    c.within("finger.sheet_thickness_mm", f.sheet_thickness_mm, 0.1, 20.0);
    for (i, v) in f.tip_size_mm.iter().enumerate() {
        c.positive_max(&format!("finger.tip_size_mm[{i}]"), *v, PART_MAX_MM);
    }
    c.positive_max("finger.tip_mass_g", f.tip_mass_g, MASS_MAX_G);
    c.positive_max("finger.tip_hang_mm", f.tip_hang_mm, PART_MAX_MM);
    c.within("finger.tip_friction", f.tip_friction, 0.0, 2.0);
    for (name, s) in [("bar", &f.bar), ("cross", &f.cross)] {
        let key = |k: &str| format!("finger.{name}.{k}");
        c.positive_max(
            &key("t1_stiffness_nm_per_rad"),
            s.t1_stiffness_nm_per_rad,
            ROT_STIFFNESS_MAX,
        );
        c.non_negative_max(
            &key("t1_damping_nms_per_rad"),
            s.t1_damping_nms_per_rad,
            ROT_DAMPING_MAX,
        );
        c.positive_max(
            &key("t2_stiffness_nm_per_rad"),
            s.t2_stiffness_nm_per_rad,
            ROT_STIFFNESS_MAX,
        );
        c.non_negative_max(
            &key("t2_damping_nms_per_rad"),
            s.t2_damping_nms_per_rad,
            ROT_DAMPING_MAX,
        );
        c.positive_max(
            &key("d_stiffness_n_per_m"),
            s.d_stiffness_n_per_m,
            LIN_STIFFNESS_MAX,
        );
        c.non_negative_max(
            &key("d_damping_ns_per_m"),
            s.d_damping_ns_per_m,
            LIN_DAMPING_MAX,
        );
    }
}

pub(super) fn check_sensor(c: &mut Checker<'_>, s: &SensorSection) {
    c.within("sensor.period_ms", s.period_ms, 0.5, 100.0);
    c.positive_max(
        "sensor.tilt_range_deg",
        s.tilt_range_deg,
        TILT_RANGE_MAX_DEG,
    );
    c.positive_max("sensor.tilt_step_deg", s.tilt_step_deg, TILT_RANGE_MAX_DEG);
    c.non_negative_max(
        "sensor.depression_min_mm",
        s.depression_min_mm,
        DEPRESSION_MAX_MM,
    );
    c.positive_max(
        "sensor.depression_step_mm",
        s.depression_step_mm,
        DEPRESSION_MAX_MM,
    );
    c.larger(
        "sensor.depression_max_mm",
        s.depression_max_mm,
        "sensor.depression_min_mm",
        s.depression_min_mm,
    );
    c.non_negative_max(
        "sensor.depression_max_mm",
        s.depression_max_mm,
        DEPRESSION_MAX_MM,
    );
    c.within(
        "sensor.depression_rest_mm",
        s.depression_rest_mm,
        s.depression_min_mm,
        s.depression_max_mm,
    );
    c.non_negative_max(
        "sensor.tilt_noise_deg",
        s.tilt_noise_deg,
        TILT_RANGE_MAX_DEG,
    );
    c.non_negative_max(
        "sensor.depression_noise_mm",
        s.depression_noise_mm,
        DEPRESSION_MAX_MM,
    );
    if let Some(t) = &s.tare {
        c.offsets("sensor.tare", t, s.tilt_range_deg, s.depression_max_mm);
    }
    if let Some(m) = s.rest_margin_mm {
        c.within("sensor.rest_margin_mm", m, 0.0, s.depression_max_mm);
    }
}
