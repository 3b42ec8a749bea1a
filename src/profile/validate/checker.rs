//! The rule helpers every section check uses; the first failing rule is kept.

use crate::profile::error::ProfileError;
use crate::profile::raw::{BinSection, SensorOffsets};
use std::path::Path;

/// Collects the first failing rule.
pub(super) struct Checker<'a> {
    pub(super) file: &'a Path,
    pub(super) error: Option<ProfileError>,
}

impl Checker<'_> {
    pub(super) fn fail(
        &mut self,
        key: &str,
        value: impl std::fmt::Display,
        rule: impl Into<String>,
    ) {
        if self.error.is_none() {
            self.error = Some(ProfileError::Invalid {
                file: self.file.display().to_string(),
                key: key.to_string(),
                // A value may be a user's megabyte of text: quote only its start.
                value: crate::fsio::quote(&value.to_string()),
                rule: rule.into(),
            });
        }
    }
    pub(super) fn finite(&mut self, key: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.fail(key, v, "must be a finite number");
            return false;
        }
        true
    }
    pub(super) fn positive(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v <= 0.0 {
            self.fail(key, fmt_f(v), "must be > 0");
        }
    }
    /// `0 < v <= hi`: positive, and no larger than a physically plausible `hi`.
    pub(super) fn positive_max(&mut self, key: &str, v: f64, hi: f64) {
        self.positive(key, v);
        if v.is_finite() && v > hi {
            self.fail(key, fmt_f(v), format!("must be at most {hi}"));
        }
    }
    pub(super) fn non_negative(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v < 0.0 {
            self.fail(key, fmt_f(v), "must be >= 0");
        }
    }
    /// `0 <= v <= hi`.
    pub(super) fn non_negative_max(&mut self, key: &str, v: f64, hi: f64) {
        self.non_negative(key, v);
        if v.is_finite() && v > hi {
            self.fail(key, fmt_f(v), format!("must be at most {hi}"));
        }
    }
    /// `key` (= `v`) must be larger than `other_key` (= `other`).
    pub(super) fn larger(&mut self, key: &str, v: f64, other_key: &str, other: f64) {
        if v <= other {
            self.fail(key, fmt_f(v), format!("must be larger than {other_key}"));
        }
    }
    pub(super) fn within(&mut self, key: &str, v: f64, lo: f64, hi: f64) {
        if self.finite(key, v) && !(lo..=hi).contains(&v) {
            self.fail(key, fmt_f(v), format!("must be within {lo}..={hi}"));
        }
    }
    pub(super) fn count(&mut self, key: &str, v: u64, lo: u64, hi: u64) {
        if !(lo..=hi).contains(&v) {
            self.fail(key, v, format!("must be within {lo}..={hi}"));
        }
    }
    /// Rest offsets: finite, tilts inside the tilt range, d inside ±the depression range.
    pub(super) fn offsets(&mut self, key: &str, o: &SensorOffsets, tilt_range: f64, d_max: f64) {
        for (i, f) in [&o.finger1, &o.finger2].into_iter().enumerate() {
            let k = format!("{key}.finger{}", i + 1);
            self.within(&format!("{k}.t1_deg"), f.t1_deg, -tilt_range, tilt_range);
            self.within(&format!("{k}.t2_deg"), f.t2_deg, -tilt_range, tilt_range);
            self.within(&format!("{k}.d_mm"), f.d_mm, -d_max, d_max);
        }
    }
    pub(super) fn bin(&mut self, key: &str, b: &BinSection) {
        for (i, v) in b.center_mm.iter().enumerate() {
            self.finite(&format!("{key}.center_mm[{i}]"), *v);
        }
        for (i, v) in b.size_mm.iter().enumerate() {
            self.positive_max(
                &format!("{key}.size_mm[{i}]"),
                *v,
                super::limits::BIN_SIZE_MAX_MM,
            );
        }
        self.within(&format!("{key}.yaw_deg"), b.yaw_deg, -180.0, 180.0);
    }
    /// A folder or file name inside the project's folders: no path, no `..`, not hidden.
    pub(super) fn plain_name(&mut self, key: &str, name: &str) {
        let plain = !name.trim().is_empty()
            && name.len() <= 255
            && !name.starts_with('.')
            && !name.contains(['/', '\\', '\0']);
        if !plain {
            self.fail(
                key,
                format!("{name:?}"),
                "must be a plain folder name (no `/`, `\\`, or leading `.`; at most 255 bytes)",
            );
        }
    }
}

/// Debug-format floats so `-3.0` stays `-3.0` in messages.
pub(super) fn fmt_f(v: f64) -> String {
    format!("{v:?}")
}
