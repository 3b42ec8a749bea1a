//! Measuring the real finger and sensors (issue 41), the pure half: the sensor check and tare
//! ([`rest`]), the free-decay fit ([`decay`]), the tip model that turns frequencies, damping
//! ratios and a known weight into the sheet's constants ([`finger`]), and the comment-keeping
//! profile writer ([`patch`]). Driving a rig through the measurements is the application layer's `identify` module.

pub mod decay;
pub mod finger;
pub mod patch;
pub mod rest;

use crate::sensor::{CHANNELS, Sample};
use decay::{Decay, DecayError};
use finger::Tilt;
use patch::Edit;

/// Poorest fit accepted: under this the trace is not a free decay (a bolt held, a hand not
/// still, too little ringing for the sensor's step), so nothing is written.
pub const MIN_R2: f64 = 0.8;
/// The fit covers this many decay times 1/σ of a first fit over the whole trace …
pub const DECAY_TIMES: f64 = 4.0;
/// … but at least this many samples.
pub const MIN_FIT_SAMPLES: usize = 40;
/// Frequency range a tip's ringing is sought in, Hz (under the 100 Hz Nyquist of a 5 ms TK-01).
pub const BAND_HZ: (f64, f64) = (1.0, 60.0);

/// One tilt DoF from both fingers' ringing.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TiltFit {
    pub tilt: Tilt,
    /// Finger 1, finger 2.
    pub fits: [Decay; 2],
    /// Means of both fingers.
    pub natural_hz: f64,
    pub zeta: f64,
    pub r2: f64,
    /// N·m/rad and N·m·s/rad.
    pub stiffness: f64,
    pub damping: f64,
}

/// t1 from the tilt of both tips under a known squeeze.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SqueezeFit {
    /// The grip force the jaws were commanded, N.
    pub force_n: f64,
    pub gauge_mm: f64,
    /// Tilt of finger 1 and 2 from their empty rest, degrees.
    pub tilt_deg: [f64; 2],
    /// N·m/rad.
    pub stiffness: f64,
}

/// The d spring from the rest with and without a known weight between the tips.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DFit {
    pub mass_g: f64,
    pub empty_sum_mm: f64,
    pub loaded_sum_mm: f64,
    /// N/m per sheet.
    pub stiffness: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    #[error("{what}: {source}")]
    Decay {
        what: String,
        #[source]
        source: DecayError,
    },
    #[error("{what}: fit R² {r2:.3} is under {MIN_R2}: not a clean free decay; nothing written")]
    PoorFit { what: String, r2: f64 },
    #[error("{channel} saturated during {what}: its reading is not the sheet's; nothing written")]
    Saturated { channel: &'static str, what: String },
    #[error(
        "a {force_n} N squeeze on the {gauge_mm} mm gauge tilted t1 by only {theta_deg:.2}°: \
         too little to read (at least 0.3°)"
    )]
    NoTilt {
        force_n: f64,
        gauge_mm: f64,
        theta_deg: f64,
    },
    #[error(
        "the {mass_g} g load lowered d1 + d2 by {drop_mm:.3} mm: too little to weigh (at least \
         0.05 mm); place more bolts"
    )]
    NoDrop { mass_g: f64, drop_mm: f64 },
}

/// First saturated channel among `channels` in `samples`, as an error naming `what`.
pub fn refuse_saturated(
    samples: &[Sample],
    channels: &[usize],
    what: &str,
) -> Result<(), IdentifyError> {
    for &c in channels {
        if samples.iter().any(|s| s.is_saturated(c)) {
            return Err(IdentifyError::Saturated {
                channel: CHANNELS[c],
                what: what.to_string(),
            });
        }
    }
    Ok(())
}

/// Fit both fingers' free decay of `tilt` (`x[i]` = finger i's channel after the stop).
pub fn tilt_fit(
    finger: &crate::profile::FingerSection,
    tilt: Tilt,
    x: [&[f64]; 2],
    dt: f64,
) -> Result<TiltFit, IdentifyError> {
    let mut fits = Vec::new();
    for (i, xi) in x.iter().enumerate() {
        let what = format!("{tilt:?} ringing of finger {}", i + 1);
        let err = |source| IdentifyError::Decay {
            what: what.clone(),
            source,
        };
        // Fit again over the ringing only — a few decay times — so the sensor noise after it
        // has died out does not count against the fit.
        let first = decay::fit(xi, dt, BAND_HZ.0, BAND_HZ.1).map_err(err)?;
        let keep = ((DECAY_TIMES / first.sigma.max(1e-3)) / dt).ceil() as usize;
        let keep = keep.clamp(MIN_FIT_SAMPLES.min(xi.len()), xi.len());
        let d = decay::fit(&xi[..keep], dt, BAND_HZ.0, BAND_HZ.1).map_err(err)?;
        if d.r2 < MIN_R2 {
            return Err(IdentifyError::PoorFit { what, r2: d.r2 });
        }
        fits.push(d);
    }
    let fits = [fits[0], fits[1]];
    let natural_hz = 0.5 * (fits[0].natural_hz + fits[1].natural_hz);
    let zeta = 0.5 * (fits[0].zeta + fits[1].zeta);
    let (stiffness, damping) = finger::tilt_constants(finger, tilt, natural_hz, zeta);
    Ok(TiltFit {
        tilt,
        fits,
        natural_hz,
        zeta,
        r2: fits[0].r2.min(fits[1].r2),
        stiffness,
        damping,
    })
}

/// Height of the gauge block squeezed for t1, mm: thin, so the lever is known — a squeezed tip
/// tilts and bears on the gauge's upper edge, `tip_hang_mm − GAUGE_HEIGHT_MM / 2` below the
/// sheet.
pub const GAUGE_HEIGHT_MM: f64 = 2.0;

/// t1 from the squeeze: the jaws close with `force_n` on a gauge `gauge_mm` wide and
/// [`GAUGE_HEIGHT_MM`] high centred on the tips; each tip bears on its upper edge, a lever L
/// below the sheet, and t1 tilts from its empty rest by θ = F·L / (k + m·g·h). (t1 rings far
/// above the sensor's Nyquist frequency, so its damping is not measured.)
pub fn squeeze_fit(
    finger: &crate::profile::FingerSection,
    empty: &[Sample],
    squeezed: &[Sample],
    force_n: f64,
    gauge_mm: f64,
) -> Result<SqueezeFit, IdentifyError> {
    refuse_saturated(squeezed, &[0, 1], "the squeeze")?;
    let mean = |v: &[Sample], i: usize| {
        v.iter().map(|s| s.fingers[i].t1).sum::<f64>() / v.len().max(1) as f64
    };
    let tilt: Vec<f64> = (0..2)
        .map(|i| (mean(squeezed, i) - mean(empty, i)).abs())
        .collect();
    let theta_deg = 0.5 * (tilt[0] + tilt[1]);
    if theta_deg < 0.3 {
        return Err(IdentifyError::NoTilt {
            force_n,
            gauge_mm,
            theta_deg,
        });
    }
    let lever = (finger.tip_hang_mm - GAUGE_HEIGHT_MM / 2.0) * 1e-3;
    Ok(SqueezeFit {
        force_n,
        gauge_mm,
        tilt_deg: [tilt[0], tilt[1]],
        stiffness: force_n * lever / theta_deg.to_radians() - finger::pendulum(finger),
    })
}

/// Mean d1 + d2 of still samples.
pub fn mean_d_sum(samples: &[Sample]) -> f64 {
    samples.iter().map(Sample::d_sum).sum::<f64>() / samples.len().max(1) as f64
}

/// The d spring from still samples without and with `mass_g` between the tips.
pub fn d_fit(empty: &[Sample], loaded: &[Sample], mass_g: f64) -> Result<DFit, IdentifyError> {
    refuse_saturated(empty, &[4, 5], "the empty rest")?;
    refuse_saturated(loaded, &[4, 5], "the loaded rest")?;
    let (e, l) = (mean_d_sum(empty), mean_d_sum(loaded));
    let drop_mm = e - l;
    if drop_mm < 0.05 {
        return Err(IdentifyError::NoDrop { mass_g, drop_mm });
    }
    Ok(DFit {
        mass_g,
        empty_sum_mm: e,
        loaded_sum_mm: l,
        stiffness: finger::d_stiffness(mass_g, drop_mm),
    })
}

/// Everything one identification measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Identification {
    pub t1: SqueezeFit,
    pub t2: TiltFit,
    pub d: DFit,
}

impl Identification {
    /// The profile edits of `[finger.<sheet>]`, each commented with its source.
    pub fn edits(&self, sheet: &str, date: &str, record: &str) -> Vec<Edit> {
        let table = vec!["finger".to_string(), sheet.to_string()];
        let tilt = |t: &TiltFit, name: &str| {
            let c = format!(
                "identified {date} from {record}: f {:.2} Hz, ζ {:.3}, fit R² {:.3}",
                t.natural_hz, t.zeta, t.r2
            );
            [
                Edit {
                    table: table.clone(),
                    key: format!("{name}_stiffness_nm_per_rad"),
                    value: t.stiffness,
                    comment: c.clone(),
                },
                Edit {
                    table: table.clone(),
                    key: format!("{name}_damping_nms_per_rad"),
                    value: t.damping,
                    comment: c,
                },
            ]
        };
        let mut v: Vec<Edit> = tilt(&self.t2, "t2").into_iter().collect();
        let t1 = &self.t1;
        v.push(Edit {
            table: table.clone(),
            key: "t1_stiffness_nm_per_rad".into(),
            value: t1.stiffness,
            comment: format!(
                "identified {date} from {record}: t1 {:.2}°/{:.2}° at {} N (grasp.close_force_n) on a \
                 {} mm gauge",
                t1.tilt_deg[0], t1.tilt_deg[1], t1.force_n, t1.gauge_mm
            ),
        });
        v.push(Edit {
            table,
            key: "d_stiffness_n_per_m".into(),
            value: self.d.stiffness,
            comment: format!(
                "identified {date} from {record}: {} g lowered d1 + d2 {:.3} → {:.3} mm",
                self.d.mass_g, self.d.empty_sum_mm, self.d.loaded_sum_mm
            ),
        });
        v
    }
}
