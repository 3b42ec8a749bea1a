//! What a TK-01 can read: training refuses a sample with a reading outside it (a hand-edited or
//! corrupted cell such as `1e160` is finite, but its square overflows the scaler into NaN).

use crate::profile::SensorSection;
use crate::sensor::CHANNELS;
use crate::trace::Trace;

/// Per channel, the lowest and highest reading a sample may hold: the sensor's range widened by
/// its whole span on each side, so a tare offset or a re-zeroed channel still passes while a
/// value no sensor can give does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    lo: [f64; 6],
    hi: [f64; 6],
}

impl Bounds {
    pub fn from_sensor(s: &SensorSection) -> Bounds {
        let tilt = 2.0 * s.tilt_range_deg.abs();
        let span = (s.depression_max_mm - s.depression_min_mm).abs();
        let (dlo, dhi) = (s.depression_min_mm - span, s.depression_max_mm + span);
        Bounds {
            lo: [-tilt, -tilt, -tilt, -tilt, dlo, dlo],
            hi: [tilt, tilt, tilt, tilt, dhi, dhi],
        }
    }

    /// The first reading outside the bounds (or not finite), named by row and channel.
    pub fn check_trace(&self, trace: &Trace) -> Result<(), String> {
        if let Some(t) = trace.t.iter().find(|t| !t.is_finite()) {
            return Err(format!("time {t} is not finite"));
        }
        for (row, r) in trace.rows.iter().enumerate() {
            for (c, v) in r.iter().enumerate() {
                if !(v.is_finite() && (self.lo[c]..=self.hi[c]).contains(v)) {
                    let unit = if c < 4 { "°" } else { " mm" };
                    return Err(format!(
                        "{} = {} in row {} is outside what the sensor can read ({}{unit} to \
                         {}{unit})",
                        CHANNELS[c],
                        short(*v),
                        row + 1,
                        self.lo[c],
                        self.hi[c]
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A number as a reader takes it in: `1e160`, not 160 digits.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Every band feature finite (a check behind [`Bounds::check_trace`], in case the spectrum of
/// plausible readings still overflowed).
pub fn check_features(f: &[f64]) -> Result<(), String> {
    match f.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("feature {i} is {} (not finite)", short(f[i]))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor() -> SensorSection {
        crate::profile::Profile::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/m6-sim.toml"),
        )
        .unwrap()
        .sensor()
        .clone()
    }

    #[test]
    fn a_reading_past_the_sensor_is_named_and_one_inside_passes() {
        let b = Bounds::from_sensor(&sensor());
        let mut tr = Trace::new(0.005);
        tr.t = vec![0.0, 0.005];
        tr.rows = vec![[0.5, -0.5, 3.9, -3.9, 0.7, 0.7]; 2];
        assert_eq!(b.check_trace(&tr), Ok(()));
        tr.rows[1][3] = 1e160;
        let e = b.check_trace(&tr).unwrap_err();
        assert!(e.starts_with("t22 = 1e160 in row 2 is outside"), "{e}");
        assert!(e.contains("-8° to 8°"), "{e}");
        tr.rows[1][3] = 0.0;
        tr.rows[0][4] = -2.0;
        assert!(
            b.check_trace(&tr)
                .unwrap_err()
                .starts_with("d1 = -2 in row 1")
        );
        assert!(
            check_features(&[1.0, f64::NAN])
                .unwrap_err()
                .contains("feature 1")
        );
    }
}
