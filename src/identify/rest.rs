//! The sensor check: what both TK-01s read with the fingers free — per finger and channel the
//! rest (mean), the noise (standard deviation), how often the channel sat at an end of its range
//! — the frame rate, and whether an unloaded sheet rests too near the floor or the ceiling. The
//! tare is the rest itself: t1 and t2 should read 0 on a free finger, d should read
//! `sensor.depression_rest_mm`.

use crate::profile::{ChannelOffsets, SensorOffsets, SensorSection};
use crate::sensor::{CHANNELS, Sample};

/// Default `sensor.rest_margin_mm`.
pub const REST_MARGIN_MM: f64 = 0.2;

/// Statistics of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ChannelStats {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    /// Samples with the channel at an end of its range.
    pub saturated: u64,
}

/// What [`check`] found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RestReport {
    pub samples: u64,
    /// Rig seconds covered by the samples.
    pub seconds: f64,
    /// Samples per second of rig time.
    pub rate_hz: f64,
    /// Per channel, in [`CHANNELS`] order.
    pub channels: [ChannelStats; 6],
    /// Plain-language warnings (a sheet resting near the floor or ceiling, a saturated channel).
    pub warnings: Vec<String>,
}

impl RestReport {
    /// The offsets that make these rests read as a free finger should: t1 = t2 = 0 and
    /// d = `sensor.depression_rest_mm`.
    pub fn tare(&self, sensor: &SensorSection) -> SensorOffsets {
        let c = &self.channels;
        let f = |i: usize| ChannelOffsets {
            t1_deg: c[i].mean,
            t2_deg: c[2 + i].mean,
            d_mm: c[4 + i].mean - sensor.depression_rest_mm,
        };
        SensorOffsets {
            finger1: f(0),
            finger2: f(1),
        }
    }

    /// True when any channel saturated: its rest cannot be trusted.
    pub fn any_saturated(&self) -> bool {
        self.channels.iter().any(|c| c.saturated > 0)
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RestError {
    #[error("{0} samples is too few for a sensor check (at least 20)")]
    TooFew(usize),
}

/// Statistics of `samples` read with the fingers free, against the ranges of `sensor`.
pub fn check(samples: &[Sample], sensor: &SensorSection) -> Result<RestReport, RestError> {
    if samples.len() < 20 {
        return Err(RestError::TooFew(samples.len()));
    }
    let n = samples.len() as f64;
    let mut channels = [ChannelStats::default(); 6];
    for (k, st) in channels.iter_mut().enumerate() {
        let v: Vec<f64> = samples.iter().map(|s| s.channels()[k]).collect();
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        *st = ChannelStats {
            mean,
            std: var.sqrt(),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            saturated: samples.iter().filter(|s| s.is_saturated(k)).count() as u64,
        };
    }
    let span = samples[samples.len() - 1].t - samples[0].t;
    let seconds = span + sensor.period_ms * 1e-3;
    let rate_hz = if span > 0.0 { (n - 1.0) / span } else { 0.0 };
    let margin = sensor.rest_margin_mm.unwrap_or(REST_MARGIN_MM);
    let mut warnings = Vec::new();
    for (i, st) in channels[4..].iter().enumerate() {
        let (floor, ceil) = (sensor.depression_min_mm, sensor.depression_max_mm);
        if st.mean - floor < margin {
            warnings.push(format!(
                "finger {}: d rests at {:.3} mm, within {margin} mm of the {floor} mm floor: a \
                 sheet pulled down by a wedged bolt clips and weighs light — mount the sensor \
                 farther",
                i + 1,
                st.mean
            ));
        }
        if ceil - st.mean < margin {
            warnings.push(format!(
                "finger {}: d rests at {:.3} mm, within {margin} mm of the {ceil} mm ceiling: a \
                 pressed sheet saturates — mount the sensor nearer",
                i + 1,
                st.mean
            ));
        }
    }
    for (k, st) in channels.iter().enumerate() {
        if st.saturated > 0 {
            warnings.push(format!(
                "{} sat at an end of its range in {} of {} samples with the fingers free",
                CHANNELS[k],
                st.saturated,
                samples.len()
            ));
        }
    }
    Ok(RestReport {
        samples: samples.len() as u64,
        seconds,
        rate_hz,
        channels,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::FingerReading;

    fn sensor() -> SensorSection {
        crate::profile::Profile::load(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/m6-sim.toml"))
            .unwrap()
            .sensor()
            .clone()
    }

    fn sample(k: u64, d1: f64, d2: f64, t12: f64) -> Sample {
        Sample {
            seq: k,
            t: k as f64 * 0.005,
            fingers: [
                FingerReading {
                    t1: 0.0,
                    t2: 0.1,
                    d: d1,
                },
                FingerReading {
                    t1: t12,
                    t2: 0.0,
                    d: d2,
                },
            ],
            saturated: 0,
        }
    }

    #[test]
    fn rests_rate_and_tare_come_from_the_means() {
        let s: Vec<Sample> = (0..200)
            .map(|k| sample(k, 0.55, if k % 2 == 0 { 0.89 } else { 0.91 }, 0.4))
            .collect();
        let r = check(&s, &sensor()).unwrap();
        assert!((r.rate_hz - 200.0).abs() < 1e-9, "{}", r.rate_hz);
        assert!((r.channels[5].mean - 0.90).abs() < 1e-12);
        assert!(
            (r.channels[5].std - 0.01).abs() < 1e-4,
            "{}",
            r.channels[5].std
        );
        let t = r.tare(&sensor());
        assert!((t.finger2.t1_deg - 0.4).abs() < 1e-12);
        assert!((t.finger1.t2_deg - 0.1).abs() < 1e-12);
        assert!((t.finger1.d_mm - (0.55 - 0.70)).abs() < 1e-12);
        assert!((t.finger2.d_mm - 0.20).abs() < 1e-12);
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    }

    #[test]
    fn a_sheet_resting_near_the_floor_or_ceiling_is_warned_about() {
        let s: Vec<Sample> = (0..50).map(|k| sample(k, 0.30, 1.90, 0.0)).collect();
        let r = check(&s, &sensor()).unwrap();
        assert_eq!(r.warnings.len(), 2, "{:?}", r.warnings);
        assert!(r.warnings[0].contains("finger 1") && r.warnings[0].contains("floor"));
        assert!(r.warnings[1].contains("finger 2") && r.warnings[1].contains("ceiling"));
        assert_eq!(check(&s[..5], &sensor()), Err(RestError::TooFew(5)));
    }
}
