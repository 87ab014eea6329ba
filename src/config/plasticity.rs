//! The plasticity rule of the PC→AC projection as the files describe it: the `[spiking]`
//! plasticity keys of a model (with τ_c from `[learning]`) or a protocol's `[rule]` table, and
//! their range checks. The engine turns a validated description into its own type
//! (`spiking::plasticity::StdpParams::from_rule`); this file knows nothing of the engine, so the
//! model description stays apart from its execution (as in Brian2).

use super::error::check;
use super::spiking::{DopamineMode, TagKernelKind};
use super::{ConfigError, ModelConfig};
use serde::{Deserialize, Serialize};

/// The rule: the `[spiking]` plasticity keys of the model files (same names, same meaning) and
/// τ_c. A protocol's `[rule]` table is this struct.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleConfig {
    /// A_+ of the STDP window (causal pairs, post after pre); ≥ 0.
    pub a_plus: f64,
    /// A_- of the STDP window (anti-causal pairs); < 0 potentiates them (a control).
    pub a_minus: f64,
    pub tau_plus_ms: f64,
    pub tau_minus_ms: f64,
    /// Tag time constant τ_c (ms); 0 = no trace.
    pub tau_c_ms: f64,
    pub tag_kernel: TagKernelKind,
    /// Rise time of the `rise_decay` kernel (ms); unused by the exponential tag.
    pub tau_rise_ms: f64,
    pub dopamine: DopamineMode,
    /// Decay time of the dopamine concentration in the decaying mode (ms).
    pub tau_d_ms: f64,
    /// Dopamine baseline b of the decaying mode: `dw/dt = η_s (D − b) c`.
    pub dopamine_baseline: f64,
    /// `[]` (no bounds) or `[w_min, w_max]`.
    pub weight_bounds: Vec<f64>,
}

impl RuleConfig {
    /// The rule of a model with a `[spiking]` section (τ_c from `[learning]`); `None` without one.
    pub fn of_model(cfg: &ModelConfig) -> Option<Self> {
        let s = cfg.spiking.as_ref()?;
        Some(Self {
            a_plus: s.a_plus,
            a_minus: s.a_minus,
            tau_plus_ms: s.tau_plus_ms,
            tau_minus_ms: s.tau_minus_ms,
            tau_c_ms: cfg.learning.tau_c_ms,
            tag_kernel: s.tag_kernel,
            tau_rise_ms: s.tau_rise_ms,
            dopamine: s.dopamine,
            tau_d_ms: s.tau_d_ms,
            dopamine_baseline: s.dopamine_baseline,
            weight_bounds: s.weight_bounds.clone(),
        })
    }

    /// `[w_min, w_max]`, or `None` for no bounds (call after [`Self::validate`]).
    pub fn bounds(&self) -> Option<[f64; 2]> {
        match self.weight_bounds[..] {
            [lo, hi] => Some([lo, hi]),
            _ => None,
        }
    }

    /// Range checks of every rule parameter, the field names given by `name` (the model files
    /// and the protocol files name them differently). Refuses non-finite numbers.
    pub fn validate(&self, name: &dyn Fn(&str) -> String) -> Result<(), ConfigError> {
        if !matches!(self.weight_bounds.len(), 0 | 2) {
            return Err(ConfigError::out_of_range(
                &name("weight_bounds"),
                &format!("{:?}", self.weight_bounds),
                "[] (no bounds) or [w_min, w_max]",
            ));
        }
        let fin = |k: &str, v: f64, ok: bool, allowed: &str| check(&name(k), v, ok && v.is_finite(), allowed);
        fin("a_plus", self.a_plus, self.a_plus >= 0.0, "≥ 0, finite")?;
        fin("a_minus", self.a_minus, true, "finite (< 0: anti-causal potentiation, a control)")?;
        fin("tau_plus_ms", self.tau_plus_ms, self.tau_plus_ms > 0.0, "> 0, finite")?;
        fin("tau_minus_ms", self.tau_minus_ms, self.tau_minus_ms > 0.0, "> 0, finite")?;
        fin("tau_c_ms", self.tau_c_ms, self.tau_c_ms >= 0.0, "≥ 0 (0 = no trace), finite")?;
        fin("tau_d_ms", self.tau_d_ms, self.tau_d_ms > 0.0, "> 0, finite")?;
        if self.tag_kernel == TagKernelKind::RiseDecay {
            fin(
                "tau_rise_ms",
                self.tau_rise_ms,
                self.tau_rise_ms > 0.0 && self.tau_rise_ms < self.tau_c_ms,
                &format!("in (0, tau_c_ms = {}) with tag_kernel = \"rise_decay\"", self.tau_c_ms),
            )?;
        }
        match self.dopamine {
            DopamineMode::Pulse => fin(
                "dopamine_baseline",
                self.dopamine_baseline,
                self.dopamine_baseline == 0.0,
                "0 with dopamine = \"pulse\" (a baseline needs dopamine = \"decaying\")",
            )?,
            DopamineMode::Decaying => fin("dopamine_baseline", self.dopamine_baseline, true, "finite")?,
        }
        if let Some([lo, hi]) = self.bounds() {
            fin("weight_bounds", lo, lo < hi, "[w_min, w_max] with w_min < w_max, finite, or []")?;
            fin("weight_bounds", hi, true, "[w_min, w_max] with w_min < w_max, finite, or []")?;
        }
        Ok(())
    }
}
