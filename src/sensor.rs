//! The TK-01 proximity sensor: what one finger reports every 5 ms, and the model that turns a
//! physical deflection into a reading (offset, noise, clamp, quantize, saturation flag).
//!
//! Sign conventions, in the hand frame (z up, the fingers close along y, finger 1 on the +y side):
//! `t1 > 0` when the fingertip swings toward +y, `t2 > 0` when it swings toward +x, and `d` grows
//! as the tip is pushed up into the sheet. With these, positive gains in Eqs. 1–5 move the hand so
//! that the deformation shrinks.

use crate::profile::{SensorOffsets, SensorSection};
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// Channel order used by every six-channel array: t11, t12, t21, t22, d1, d2 (paper Fig. 3).
pub const CHANNELS: [&str; 6] = ["t11", "t12", "t21", "t22", "d1", "d2"];

/// Index of a channel name in [`CHANNELS`].
pub fn channel_index(name: &str) -> Option<usize> {
    CHANNELS.iter().position(|c| *c == name)
}

/// One finger's reading: tilts in degrees, depression in mm.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FingerReading {
    pub t1: f64,
    pub t2: f64,
    pub d: f64,
}

/// Both fingers at one instant. `t` is rig time in seconds (simulated, or host monotonic).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    pub seq: u64,
    pub t: f64,
    pub fingers: [FingerReading; 2],
    /// Bit i set when channel `CHANNELS[i]` sits at the end of its range.
    pub saturated: u8,
}

impl Sample {
    /// d1 + d2, mm: what Eq. 3 settles, what riding over a bolt raises and what a held weight
    /// lowers.
    pub fn d_sum(&self) -> f64 {
        self.fingers[0].d + self.fingers[1].d
    }

    /// The six channels in [`CHANNELS`] order.
    pub fn channels(&self) -> [f64; 6] {
        let [a, b] = self.fingers;
        [a.t1, b.t1, a.t2, b.t2, a.d, b.d]
    }

    pub fn is_saturated(&self, channel: usize) -> bool {
        self.saturated & (1 << channel) != 0
    }

    /// d1 or d2 (channels 4 and 5 of [`CHANNELS`]) at an end of its range: [`Self::d_sum`] is
    /// then not the sheets' deflection.
    pub fn d_saturated(&self) -> bool {
        self.is_saturated(4) || self.is_saturated(5)
    }

    /// This sample with each finger's rest offsets subtracted (the tare); the saturation bits
    /// stay the raw channels'.
    pub fn tared(&self, tare: &SensorOffsets) -> Sample {
        let mut s = *self;
        for (i, f) in s.fingers.iter_mut().enumerate() {
            let o = tare.finger(i);
            f.t1 -= o.t1_deg;
            f.t2 -= o.t2_deg;
            f.d -= o.d_mm;
        }
        s
    }
}

/// The physical deflection of one finger's compliant sheet (what the sim measures).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deflection {
    pub t1_deg: f64,
    pub t2_deg: f64,
    /// Depression past the rest position, mm (negative = the tip hangs lower than at rest).
    pub depression_mm: f64,
}

/// A quantized value and whether it was clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantized {
    pub value: f64,
    pub saturated: bool,
}

/// Clamp to `[lo, hi]`, then round to the nearest multiple of `step`. Rounding is done in whole
/// steps so values print cleanly (0.3, not 0.30000000000000004).
pub fn quantize(v: f64, lo: f64, hi: f64, step: f64) -> Quantized {
    let saturated = v <= lo || v >= hi;
    let clamped = v.clamp(lo, hi);
    let steps = (clamped / step).round();
    // Keep the result inside the range even if `lo`/`hi` are not multiples of `step`.
    let mut value = steps * step;
    if value < lo {
        value = (lo / step).ceil() * step;
    }
    if value > hi {
        value = (hi / step).floor() * step;
    }
    // Snap away binary noise from the multiplication.
    let decimals = (-step.log10()).ceil().max(0.0) as i32 + 1;
    let scale = 10f64.powi(decimals);
    Quantized {
        value: (value * scale).round() / scale,
        saturated,
    }
}

/// The TK-01 model of one profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Tk01 {
    pub cfg: SensorSection,
    /// The sensors' own rest offsets (a simulated world's), added before the clamp; `None` adds
    /// nothing, so an untouched profile reads bit for bit as before.
    pub offsets: Option<SensorOffsets>,
}

impl Tk01 {
    pub fn new(cfg: &SensorSection) -> Tk01 {
        Tk01 {
            cfg: cfg.clone(),
            offsets: None,
        }
    }

    /// The model with rest offsets of its own (zero offsets are dropped).
    pub fn with_offsets(mut self, offsets: Option<SensorOffsets>) -> Tk01 {
        self.offsets = offsets.filter(|o| !o.is_zero());
        self
    }

    /// A reading of one finger; returns the reading and a 3-bit saturation mask (t1, t2, d).
    pub fn read(&self, x: Deflection, rng: Option<&mut Rng>) -> (FingerReading, u8) {
        self.read_finger(x, None, rng)
    }

    /// [`Self::read`] of finger `finger` (0 or 1), with that finger's rest offsets if any.
    fn read_finger(
        &self,
        mut x: Deflection,
        finger: Option<usize>,
        rng: Option<&mut Rng>,
    ) -> (FingerReading, u8) {
        if let (Some(o), Some(i)) = (&self.offsets, finger) {
            let o = o.finger(i);
            x.t1_deg += o.t1_deg;
            x.t2_deg += o.t2_deg;
            x.depression_mm += o.d_mm;
        }
        let c = &self.cfg;
        let (nt1, nt2, nd) = match rng {
            Some(r) => (
                r.normal() * c.tilt_noise_deg,
                r.normal() * c.tilt_noise_deg,
                r.normal() * c.depression_noise_mm,
            ),
            None => (0.0, 0.0, 0.0),
        };
        let t1 = quantize(
            x.t1_deg + nt1,
            -c.tilt_range_deg,
            c.tilt_range_deg,
            c.tilt_step_deg,
        );
        let t2 = quantize(
            x.t2_deg + nt2,
            -c.tilt_range_deg,
            c.tilt_range_deg,
            c.tilt_step_deg,
        );
        let d = quantize(
            c.depression_rest_mm + x.depression_mm + nd,
            c.depression_min_mm,
            c.depression_max_mm,
            c.depression_step_mm,
        );
        let mask = t1.saturated as u8 | (t2.saturated as u8) << 1 | (d.saturated as u8) << 2;
        (
            FingerReading {
                t1: t1.value,
                t2: t2.value,
                d: d.value,
            },
            mask,
        )
    }

    /// Both fingers as one [`Sample`].
    pub fn sample(
        &self,
        seq: u64,
        t: f64,
        deflections: [Deflection; 2],
        mut rng: Option<&mut Rng>,
    ) -> Sample {
        let (f1, m1) = self.read_finger(deflections[0], Some(0), rng.as_deref_mut());
        let (f2, m2) = self.read_finger(deflections[1], Some(1), rng);
        // Map per-finger (t1, t2, d) bits onto the CHANNELS order.
        let bit = |m: u8, i: u8| (m >> i) & 1;
        let saturated = bit(m1, 0)
            | bit(m2, 0) << 1
            | bit(m1, 1) << 2
            | bit(m2, 1) << 3
            | bit(m1, 2) << 4
            | bit(m2, 2) << 5;
        Sample {
            seq,
            t,
            fingers: [f1, f2],
            saturated,
        }
    }

    /// Is a reading inside the sensor's physical range? (Used to reject bad serial frames.)
    pub fn in_range(&self, r: &FingerReading) -> bool {
        let c = &self.cfg;
        let tilt_ok = |v: f64| v.is_finite() && v.abs() <= c.tilt_range_deg + 1e-9;
        tilt_ok(r.t1)
            && tilt_ok(r.t2)
            && r.d.is_finite()
            && r.d >= c.depression_min_mm - 1e-9
            && r.d <= c.depression_max_mm + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> SensorSection {
        SensorSection {
            period_ms: 5.0,
            tilt_range_deg: 4.0,
            tilt_step_deg: 0.1,
            depression_min_mm: 0.15,
            depression_max_mm: 2.0,
            depression_step_mm: 0.01,
            depression_rest_mm: 0.30,
            tilt_noise_deg: 0.0,
            depression_noise_mm: 0.0,
            tare: None,
            rest_margin_mm: None,
        }
    }

    #[test]
    fn quantizer_rounds_to_the_step() {
        assert_eq!(quantize(1.26, -4.0, 4.0, 0.1).value, 1.3);
        assert_eq!(quantize(1.24, -4.0, 4.0, 0.1).value, 1.2);
        assert_eq!(quantize(-0.04, -4.0, 4.0, 0.1).value, 0.0);
        assert_eq!(quantize(-2.35001, -4.0, 4.0, 0.1).value, -2.4);
        assert_eq!(quantize(0.734, 0.15, 2.0, 0.01).value, 0.73);
        assert!(!quantize(3.99, -4.0, 4.0, 0.1).saturated);
    }

    #[test]
    fn quantizer_clamps_and_flags_saturation() {
        let q = quantize(7.3, -4.0, 4.0, 0.1);
        assert_eq!((q.value, q.saturated), (4.0, true));
        let q = quantize(-12.0, -4.0, 4.0, 0.1);
        assert_eq!((q.value, q.saturated), (-4.0, true));
        let q = quantize(0.02, 0.15, 2.0, 0.01);
        assert_eq!((q.value, q.saturated), (0.15, true));
        let q = quantize(2.5, 0.15, 2.0, 0.01);
        assert_eq!((q.value, q.saturated), (2.0, true));
    }

    #[test]
    fn reading_adds_rest_offset_and_maps_saturation_bits() {
        let tk = Tk01::new(&cfg());
        let s = tk.sample(
            0,
            0.0,
            [
                Deflection {
                    t1_deg: 2.04,
                    t2_deg: -5.0,
                    depression_mm: 0.456,
                },
                Deflection {
                    t1_deg: -0.11,
                    t2_deg: 0.0,
                    depression_mm: 3.0,
                },
            ],
            None,
        );
        assert_eq!(
            s.fingers[0],
            FingerReading {
                t1: 2.0,
                t2: -4.0,
                d: 0.76
            }
        );
        assert_eq!(
            s.fingers[1],
            FingerReading {
                t1: -0.1,
                t2: 0.0,
                d: 2.0
            }
        );
        assert_eq!(s.channels(), [2.0, -0.1, -4.0, 0.0, 0.76, 2.0]);
        // t21 (index 2) and d2 (index 5) saturated.
        assert_eq!(s.saturated, 0b100100);
        assert!(s.is_saturated(2) && s.is_saturated(5) && !s.is_saturated(0));
    }

    #[test]
    fn noise_is_seeded() {
        let mut c = cfg();
        c.tilt_noise_deg = 0.2;
        let tk = Tk01::new(&c);
        let x = Deflection::default();
        let a = tk.read(x, Some(&mut Rng::new(5)));
        let b = tk.read(x, Some(&mut Rng::new(5)));
        assert_eq!(a, b);
    }
}
