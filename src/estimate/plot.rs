//! Class-mean spectra as a self-contained SVG (paper Figs. 12–13): top panel the three classes,
//! bottom panel the one-bolt class by grasp pose; the feature band shaded, a suggested band
//! dashed. Written by hand so it opens in any browser with no plotting crate.

use super::{CLASSES, EstimateError, FeatureExtractor, FeatureSpec, LabelledTrace};
use crate::profile::Profile;
use crate::rig::GraspPose;
use std::fmt::Write;

const W: f64 = 760.0;
const PANEL_H: f64 = 250.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const GAP: f64 = 70.0;
const COLOURS: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];

/// Mean spectrum (averaged over the chosen channels) of the samples selected by `pick`.
fn mean_spectrum(
    spectra: &[(u32, Option<GraspPose>, Vec<f64>)],
    pick: impl Fn(u32, Option<GraspPose>) -> bool,
) -> Option<(usize, Vec<f64>)> {
    let chosen: Vec<&Vec<f64>> = spectra
        .iter()
        .filter(|(c, p, _)| pick(*c, *p))
        .map(|(_, _, s)| s)
        .collect();
    let first = chosen.first()?;
    let mut m = vec![0.0; first.len()];
    for s in &chosen {
        for (a, b) in m.iter_mut().zip(s.iter()) {
            *a += b / chosen.len() as f64;
        }
    }
    Some((chosen.len(), m))
}

/// The SVG text. `suggested` is drawn dashed when given.
pub fn spectra_svg(
    samples: &[LabelledTrace],
    profile: &Profile,
    suggested: Option<[f64; 2]>,
) -> Result<String, EstimateError> {
    let spec = FeatureSpec::from_profile(profile)?;
    let ex = FeatureExtractor::new(&spec)?;
    let mut spectra = Vec::with_capacity(samples.len());
    for (i, s) in samples.iter().enumerate() {
        let sp = ex
            .spectra(&s.trace)
            .map_err(|e| EstimateError::Train(format!("sample {}: {e}", i + 1)))?;
        let n = sp.len() as f64;
        let mut avg = vec![0.0; spec.spectrum_len()];
        for ch in &sp {
            for (a, b) in avg.iter_mut().zip(ch) {
                *a += b / n;
            }
        }
        spectra.push((super::train::class_of(s.count), s.pose, avg));
    }
    let df = spec.bin_hz();
    // Show up to twice the band's top (the paper's plots stop near 40 Hz), within Nyquist.
    let f_max = (spec.band_hz[1] * 2.0)
        .max(10.0)
        .min(spec.sample_rate_hz / 2.0);
    let n_show = ((f_max / df).floor() as usize + 1).min(spec.spectrum_len());

    let mut classes = Vec::new();
    for k in 0..CLASSES as u32 {
        if let Some((n, m)) = mean_spectrum(&spectra, |c, _| c == k) {
            classes.push((
                format!("{k} bolt{} (n={n})", if k == 1 { "" } else { "s" }),
                m,
            ));
        }
    }
    let mut poses = Vec::new();
    for p in GraspPose::ALL {
        if let Some((n, m)) = mean_spectrum(&spectra, |c, q| c == 1 && q == Some(p)) {
            poses.push((format!("pose {} (n={n})", p.number()), m));
        }
    }

    let height = TOP + 2.0 * PANEL_H + GAP + 50.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{height}" viewBox="0 0 {W} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let title = format!(
        "{} — class-mean spectra of {} ({} samples)",
        profile.object().name,
        spec.channels.join(", "),
        samples.len()
    );
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
        W / 2.0,
        esc(&title)
    );
    let ctx = Panel {
        df,
        n_show,
        f_max,
        band: spec.band_hz,
        suggested,
    };
    ctx.draw(&mut svg, TOP, "by bolt count (paper Fig. 12)", &classes);
    ctx.draw(
        &mut svg,
        TOP + PANEL_H + GAP,
        "one bolt, by grasp pose (paper Fig. 13)",
        &poses,
    );
    let _ = writeln!(svg, "</svg>");
    Ok(svg)
}

struct Panel {
    df: f64,
    n_show: usize,
    f_max: f64,
    band: [f64; 2],
    suggested: Option<[f64; 2]>,
}

impl Panel {
    fn draw(&self, svg: &mut String, y0: f64, title: &str, lines: &[(String, Vec<f64>)]) {
        let x_of = |f: f64| LEFT + (W - LEFT - RIGHT) * f / self.f_max;
        let y_max = lines
            .iter()
            .flat_map(|(_, m)| m[1.min(m.len())..self.n_show.min(m.len())].iter())
            .fold(0.0f64, |a, &b| a.max(b))
            .max(1e-6)
            * 1.1;
        let y_of = |v: f64| y0 + PANEL_H * (1.0 - v / y_max);
        let _ = writeln!(
            svg,
            r#"<text x="{LEFT}" y="{}" font-size="13">{}</text>"#,
            y0 - 8.0,
            esc(title)
        );
        // Band shading and the suggestion.
        let (b0, b1) = (x_of(self.band[0]), x_of(self.band[1].min(self.f_max)));
        let _ = writeln!(
            svg,
            r##"<rect x="{b0:.1}" y="{y0}" width="{:.1}" height="{PANEL_H}" fill="#4a90d9" fill-opacity="0.12"/>"##,
            b1 - b0
        );
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" fill="#2a60a9">band {}–{} Hz</text>"##,
            b0 + 4.0,
            y0 + 14.0,
            self.band[0],
            self.band[1]
        );
        if let Some(s) = self.suggested {
            for f in s {
                let x = x_of(f.min(self.f_max));
                let _ = writeln!(
                    svg,
                    r##"<line x1="{x:.1}" y1="{y0}" x2="{x:.1}" y2="{}" stroke="#e08a00" stroke-dasharray="5,4"/>"##,
                    y0 + PANEL_H
                );
            }
            let _ = writeln!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" fill="#b06a00">suggested {:.1}–{:.1} Hz</text>"##,
                x_of(s[0].min(self.f_max)) + 4.0,
                y0 + 30.0,
                s[0],
                s[1]
            );
        }
        // Axes and ticks.
        let _ = writeln!(
            svg,
            r#"<rect x="{LEFT}" y="{y0}" width="{}" height="{PANEL_H}" fill="none" stroke="black"/>"#,
            W - LEFT - RIGHT
        );
        let step = if self.f_max > 50.0 { 10.0 } else { 5.0 };
        let mut f = 0.0;
        while f <= self.f_max + 1e-9 {
            let x = x_of(f);
            let _ = writeln!(
                svg,
                r#"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="black"/><text x="{x:.1}" y="{}" text-anchor="middle">{f}</text>"#,
                y0 + PANEL_H,
                y0 + PANEL_H + 5.0,
                y0 + PANEL_H + 18.0
            );
            f += step;
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" text-anchor="middle">frequency [Hz]</text>"#,
            LEFT + (W - LEFT - RIGHT) / 2.0,
            y0 + PANEL_H + 34.0
        );
        for i in 0..=4 {
            let v = y_max * i as f64 / 4.0;
            let y = y_of(v);
            let _ = writeln!(
                svg,
                r#"<line x1="{}" y1="{y:.1}" x2="{LEFT}" y2="{y:.1}" stroke="black"/><text x="{}" y="{:.1}" text-anchor="end">{v:.3}</text>"#,
                LEFT - 5.0,
                LEFT - 8.0,
                y + 4.0
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="16" y="{:.1}" transform="rotate(-90 16 {:.1})" text-anchor="middle">amplitude [°]</text>"#,
            y0 + PANEL_H / 2.0,
            y0 + PANEL_H / 2.0
        );
        // Lines and legend.
        for (j, (label, m)) in lines.iter().enumerate() {
            let colour = COLOURS[j % COLOURS.len()];
            let pts: Vec<String> = (0..self.n_show.min(m.len()))
                .map(|k| format!("{:.1},{:.1}", x_of(k as f64 * self.df), y_of(m[k])))
                .collect();
            let _ = writeln!(
                svg,
                r#"<polyline fill="none" stroke="{colour}" stroke-width="1.6" points="{}"/>"#,
                pts.join(" ")
            );
            let ly = y0 + 16.0 + 16.0 * j as f64;
            let lx = W - RIGHT - 170.0;
            let _ = writeln!(
                svg,
                r#"<line x1="{lx}" y1="{:.1}" x2="{}" y2="{:.1}" stroke="{colour}" stroke-width="2"/><text x="{}" y="{ly:.1}">{}</text>"#,
                ly - 4.0,
                lx + 22.0,
                ly - 4.0,
                lx + 28.0,
                esc(label)
            );
        }
        if lines.is_empty() {
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{}" text-anchor="middle">no samples</text>"#,
                LEFT + (W - LEFT - RIGHT) / 2.0,
                y0 + PANEL_H / 2.0
            );
        }
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
