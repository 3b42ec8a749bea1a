//! The Gains pane's edits: a typed or nudged value for one tunable key, checked against its
//! soft band (a value far from the one the TUI started with asks first), validated by the
//! profile, published to the workers and logged.

use super::app::{App, Confirm};
use crate::profile::Gain;
use crate::profile::tunables::{soft_band, step_of};

/// Nudge step of each of the paper's gains (same unit as the gain).
pub fn nudge_step(g: Gain) -> f64 {
    match g {
        Gain::Kx | Gain::Ky => 0.005,
        Gain::Kz => 0.05,
        Gain::Krx => 0.05,
        Gain::Krz => 0.01,
        Gain::DRef => 0.05,
        Gain::GraspThreshold => 0.1,
    }
}

/// Round to a multiple of `step`, without binary noise (0.025, not 0.025000000000000001).
pub fn snap(v: f64, step: f64) -> f64 {
    let decimals = (-step.log10()).ceil().max(0.0) as i32 + 1;
    let scale = 10f64.powi(decimals);
    ((v / step).round() * step * scale).round() / scale
}

impl App {
    /// The selected key (`section.name`).
    pub fn selected_key(&self) -> Option<&str> {
        let i = self
            .gains
            .selected
            .min(self.gains.keys.len().saturating_sub(1));
        self.gains.keys.get(i).map(|t| t.key.as_str())
    }

    /// The nudge step of key `i`: the paper's gains keep their fixed steps, the rest a tenth of
    /// the order of magnitude of the value the TUI started with.
    pub fn step_of(&self, i: usize) -> f64 {
        let Some(t) = self.gains.keys.get(i) else {
            return 0.01;
        };
        match Gain::ALL.iter().find(|g| g.key() == t.key) {
            Some(g) => nudge_step(*g),
            None => step_of(
                self.gains.reference.get(i).copied().unwrap_or(0.0),
                t.integer,
            ),
        }
    }

    /// Nudge the selected key by one step up (+1) or down (−1).
    pub fn nudge(&mut self, dir: i8) {
        let i = self.gains.selected;
        let Some(key) = self.selected_key().map(str::to_string) else {
            return;
        };
        let step = self.step_of(i);
        let v = self.profile.number(&key).unwrap_or(0.0) + f64::from(dir) * step;
        self.propose(&key, snap(v, step));
    }

    /// A new value for `key`: a valid one outside its soft band asks first, anything else is
    /// tried at once (and refused with the reason if invalid).
    pub fn propose(&mut self, key: &str, v: f64) -> bool {
        let i = self.gains.keys.iter().position(|t| t.key == key);
        let band = soft_band(
            i.and_then(|i| self.gains.reference.get(i).copied())
                .unwrap_or(v),
        );
        let valid = self.profile.clone().set_number(key, v).is_ok();
        if valid && !(band.0..=band.1).contains(&v) {
            tracing::info!("gains: {key} = {v} is outside {band:?}; asking");
            self.confirm = Some(Confirm::SoftRange {
                key: key.to_string(),
                value: v,
                band,
            });
            return false;
        }
        self.set_key(key, v)
    }

    /// Try a new value for `key`: validated by the profile, published to the workers at once.
    pub fn set_key(&mut self, key: &str, v: f64) -> bool {
        let old = self.profile.number(key);
        match self.profile.set_number(key, v) {
            Ok(()) => {
                self.live_profile.set(self.profile.clone());
                self.gains.refusal = None;
                self.gains.unsaved = true;
                self.gains.rules = self
                    .gains
                    .keys
                    .iter()
                    .map(|t| self.profile.rule_of(&t.key))
                    .collect();
                let was = old.map_or("-".into(), |o| o.to_string());
                tracing::info!("gains: {key} {was} -> {v}");
                self.notice(format!("{key}: {was} → {v} (in use from the next cycle)"));
                true
            }
            Err(e) => {
                let reason = e.to_string();
                self.error(format!("refused {key} = {v}: {reason}"));
                self.gains.refusal = Some(reason);
                false
            }
        }
    }

    /// One of the paper's gains (kept for callers that name them).
    pub fn set_gain(&mut self, g: Gain, v: f64) -> bool {
        self.set_key(g.key(), v)
    }

    /// Enter in a key's field: a number is proposed; otherwise the field stays open.
    pub(crate) fn submit_value(&mut self, key: String, text: &str) {
        let reopen = |app: &mut App| {
            app.input = Some(super::app::Input {
                target: super::app::InputTarget::Key(key.clone()),
                buffer: text.to_string(),
            })
        };
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                if !self.propose(&key, v) && self.confirm.is_none() {
                    // Keep the field open so the value can be corrected.
                    reopen(self);
                }
            }
            _ => {
                let reason = format!("not a number: {text:?}");
                self.error(format!("refused {key}: {reason}"));
                self.gains.refusal = Some(reason);
                reopen(self);
            }
        }
    }
}
