//! Protocol files (`protocols/*.toml`): which synapses, which rule, which events, what to sweep.
//! Parsed strictly (unknown keys refused), every number finite and range-checked through the
//! same [`check`] as the model files, `--set key.path=value` with the model files' semantics.
//!
//! ```toml
//! name = "window"
//! duration_ms = 12000.0     # simulated time of one run (ms)
//! record_dt_ms = 10.0       # grid on which x, y, e, c, D, w are recorded (ms)
//! n_pre = 1                 # presynaptic cells (place cells)
//! n_post = 1                # postsynaptic cells (action cells); all n_post × n_pre synapses
//! w_initial = 0.0           # every weight at t = 0
//! eta_s = 1.0               # η_s: dw/dt = η_s D c (per ms) or w += η_s δ c per pulse
//! [rule]                    # the [spiking] plasticity keys of models/spiking.toml, plus tau_c_ms
//! [events]                  # explicit: pre_ms/pre_cells, post_ms/post_cells, dopamine_ms/dopamine_amounts
//! [pairing]                 # generator: n pre→post pairings, post − pre = delta_t_ms, at rate_hz
//! [dopamine_burst]          # generator: n events of `amount` at rate_hz, delay_ms after the pairing
//! [sweep]                   # key = "dopamine_burst.delay_ms" (any numeric key), values = [...]
//! [[variant]]               # name = "...", set = { "rule.tag_kernel" = "rise_decay" }
//! ```

use crate::config::overrides::apply_override;
use crate::config::{check, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plasticity rule of a protocol: the `[spiking]` plasticity keys of the model files (same
/// names, same meaning) and τ_c, described and checked in `config/`.
pub use crate::config::RuleConfig;

/// Explicit events. A `*_cells` list is empty (every cell) or as long as its times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Events {
    #[serde(default)]
    pub pre_ms: Vec<f64>,
    #[serde(default)]
    pub pre_cells: Vec<usize>,
    #[serde(default)]
    pub post_ms: Vec<f64>,
    #[serde(default)]
    pub post_cells: Vec<usize>,
    #[serde(default)]
    pub dopamine_ms: Vec<f64>,
    #[serde(default)]
    pub dopamine_amounts: Vec<f64>,
}

/// `n` pairings of every pre cell with every post cell, the post spike `delta_t_ms` after the
/// pre spike (negative: post first), one pairing per 1/rate_hz from `start_ms`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pairing {
    pub start_ms: f64,
    pub delta_t_ms: f64,
    pub n: usize,
    pub rate_hz: f64,
}

impl Pairing {
    /// (pre, post) spike times of each pairing.
    pub fn times(&self) -> Vec<(f64, f64)> {
        (0..self.n)
            .map(|k| {
                let t = self.start_ms + k as f64 * 1000.0 / self.rate_hz;
                (t, t + self.delta_t_ms)
            })
            .collect()
    }
    /// The last spike of the block (the reference of a burst's delay).
    pub fn end_ms(&self) -> f64 {
        self.times().iter().map(|&(a, b)| a.max(b)).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// `n` dopamine events of `amount` at `rate_hz`, the first `delay_ms` after the pairing
/// block's last spike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Burst {
    pub delay_ms: f64,
    pub n: usize,
    pub rate_hz: f64,
    pub amount: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// A numeric key of the protocol as `--set` names it, e.g. `dopamine_burst.delay_ms`.
    pub key: String,
    pub values: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    pub name: String,
    /// `key.path = value` overrides of this variant.
    #[serde(default)]
    pub set: toml::Table,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Protocol {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub duration_ms: f64,
    pub record_dt_ms: f64,
    pub n_pre: usize,
    pub n_post: usize,
    pub w_initial: f64,
    pub eta_s: f64,
    pub rule: RuleConfig,
    #[serde(default)]
    pub events: Events,
    pub pairing: Option<Pairing>,
    pub dopamine_burst: Option<Burst>,
    pub sweep: Option<Sweep>,
    #[serde(default, rename = "variant")]
    pub variants: Vec<Variant>,
}

/// Most synapses, grid points and events a protocol may ask for (a lab, not a network).
const MAX_SYNAPSES: usize = 10_000;
const MAX_GRID: usize = 1_000_000;

fn finite(field: &str, v: f64, ok: bool, allowed: &str) -> Result<(), ConfigError> {
    check(field, v, ok && v.is_finite(), allowed)
}

fn count(field: &str, n: usize, lo: usize, hi: usize) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, &n.to_string(), &format!("in [{lo}, {hi}]")))
    }
}

impl Protocol {
    /// Parse, apply `--set` overrides, validate.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<(Self, toml::Value), ConfigError> {
        let mut doc: toml::Value = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        for o in overrides {
            apply_override(&mut doc, o)?;
        }
        // NaN/±inf refused anywhere in the file, as in model and experiment files.
        crate::config::reject_non_finite(&doc)?;
        let p = Self::from_value(doc.clone())?;
        p.check_budget()?;
        // Every variant × sweep value must be a valid protocol too.
        let values: Vec<Option<f64>> = match &p.sweep {
            Some(s) => s.values.iter().map(|&x| Some(x)).collect(),
            None => vec![None],
        };
        for v in &p.variant_list() {
            // The variant alone first, so that an error of its `set` is not blamed on a value.
            p.resolve(v, None)?;
            for (j, &x) in values.iter().enumerate() {
                p.resolve(v, x).map_err(|e| match x {
                    Some(x) => ConfigError::Parse(format!("sweep.values[{j}] = {}: {e}", crate::config::fmt_num(x))),
                    None => e,
                })?;
            }
        }
        Ok((p, doc))
    }

    /// The memory and work of every variant × swept value, refused before any is resolved
    /// or run ([`crate::config::budget::check_protocol`]).
    fn check_budget(&self) -> Result<(), ConfigError> {
        let n_values = self.sweep.as_ref().map_or(1, |s| s.values.len());
        let n_variants = self.variant_list().len();
        let grid = (self.duration_ms / self.record_dt_ms).floor() + 1.0;
        let drivers = format!(
            "{n_variants} variant(s) × {n_values} sweep value(s) × {grid} record points (duration_ms = {} / \
             record_dt_ms = {}) × n_pre = {} × n_post = {}",
            crate::config::fmt_num(self.duration_ms),
            crate::config::fmt_num(self.record_dt_ms),
            self.n_pre,
            self.n_post
        );
        crate::config::budget::check_protocol(n_variants * n_values, grid, self.n_pre, self.n_post, &drivers)?;
        Ok(())
    }

    fn from_value(doc: toml::Value) -> Result<Self, ConfigError> {
        let p: Protocol = doc.try_into().map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    pub fn load(path: &Path, overrides: &[String]) -> Result<(Self, toml::Value), ConfigError> {
        let text = crate::config::read_input(path)?;
        Self::from_toml_str(&text, overrides).map_err(|e| e.in_file(path))
    }

    /// The protocol of one variant (its `set` applied) and, optionally, one sweep value.
    pub fn resolve(&self, variant: &Variant, sweep_value: Option<f64>) -> Result<Protocol, ConfigError> {
        let mut doc = toml::Value::try_from(self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        if let Some(t) = doc.as_table_mut() {
            t.remove("variant");
        }
        for (k, v) in &variant.set {
            apply_override(&mut doc, &format!("{k}={v}"))
                .map_err(|e| ConfigError::Parse(format!("variant `{}`: {e}", variant.name)))?;
        }
        match (sweep_value, &self.sweep) {
            (Some(x), Some(s)) => self.resolve_sweep_value(&doc, &s.key, x),
            _ => Self::from_value(doc),
        }
    }

    fn resolve_sweep_value(&self, doc: &toml::Value, key: &str, x: f64) -> Result<Protocol, ConfigError> {
        let mut doc = doc.clone();
        if let Some(t) = doc.as_table_mut() {
            t.remove("variant");
        }
        apply_override(&mut doc, &format!("{key}={x:?}")).map_err(|e| ConfigError::Parse(format!("sweep.key: {e}")))?;
        Self::from_value(doc)
    }

    /// Every value against its allowed range; the rule through [`RuleConfig::validate`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite("duration_ms", self.duration_ms, self.duration_ms > 0.0, "> 0, finite")?;
        finite("record_dt_ms", self.record_dt_ms, self.record_dt_ms > 0.0, "> 0, finite")?;
        let grid = self.duration_ms / self.record_dt_ms;
        check("record_dt_ms", self.record_dt_ms, grid <= MAX_GRID as f64, &format!("≥ duration_ms/{MAX_GRID}"))?;
        count("n_pre", self.n_pre, 1, MAX_SYNAPSES)?;
        count("n_post", self.n_post, 1, MAX_SYNAPSES / self.n_pre)?;
        finite("w_initial", self.w_initial, true, "finite")?;
        finite("eta_s", self.eta_s, self.eta_s >= 0.0, "≥ 0, finite")?;
        self.rule.validate(&|k| format!("rule.{k}"))?;
        let d = self.duration_ms;
        let in_run = format!("in [0, duration_ms = {d}]");
        let e = &self.events;
        for (field, times) in
            [("events.pre_ms", &e.pre_ms), ("events.post_ms", &e.post_ms), ("events.dopamine_ms", &e.dopamine_ms)]
        {
            for &t in times.iter() {
                finite(field, t, (0.0..=d).contains(&t), &in_run)?;
            }
        }
        for (field, cells, times, n) in [
            ("events.pre_cells", &e.pre_cells, &e.pre_ms, self.n_pre),
            ("events.post_cells", &e.post_cells, &e.post_ms, self.n_post),
        ] {
            if !cells.is_empty() && cells.len() != times.len() {
                return Err(ConfigError::out_of_range(
                    field,
                    &format!("{} cells", cells.len()),
                    &format!("[] (every cell) or one per time ({})", times.len()),
                ));
            }
            for &c in cells.iter() {
                count(field, c, 0, n - 1)?;
            }
        }
        if e.dopamine_amounts.len() != e.dopamine_ms.len() {
            return Err(ConfigError::out_of_range(
                "events.dopamine_amounts",
                &format!("{} amounts", e.dopamine_amounts.len()),
                &format!("one per dopamine time in events.dopamine_ms ({})", e.dopamine_ms.len()),
            ));
        }
        for &a in &e.dopamine_amounts {
            finite("events.dopamine_amounts", a, true, "finite")?;
        }
        if let Some(p) = &self.pairing {
            count("pairing.n", p.n, 1, 100_000)?;
            finite("pairing.rate_hz", p.rate_hz, p.rate_hz > 0.0, "> 0, finite")?;
            finite("pairing.delta_t_ms", p.delta_t_ms, true, "finite")?;
            finite("pairing.start_ms", p.start_ms, true, "finite")?;
            for (a, b) in p.times() {
                let first = a.min(b);
                let last = a.max(b);
                finite(
                    "pairing.start_ms",
                    p.start_ms,
                    first >= 0.0 && last <= d,
                    &format!("every pairing spike (pairing.start_ms + pairing.delta_t_ms, pairing.n at pairing.rate_hz) {in_run}"),
                )?;
            }
        }
        if let Some(b) = &self.dopamine_burst {
            let Some(p) = &self.pairing else {
                return Err(ConfigError::Missing(
                    "pairing".into(),
                    "dopamine_burst.delay_ms counts from the pairing".into(),
                ));
            };
            count("dopamine_burst.n", b.n, 1, 100_000)?;
            finite("dopamine_burst.rate_hz", b.rate_hz, b.rate_hz > 0.0, "> 0, finite")?;
            finite("dopamine_burst.amount", b.amount, true, "finite")?;
            let start = p.end_ms() + b.delay_ms;
            let end = start + (b.n - 1) as f64 * 1000.0 / b.rate_hz;
            finite(
                "dopamine_burst.delay_ms",
                b.delay_ms,
                start >= 0.0 && end <= d,
                &format!(
                    "every burst event {in_run} (pairing ends at {} ms, pairing.start_ms = {})",
                    p.end_ms(),
                    p.start_ms
                ),
            )?;
        }
        if let Some(s) = &self.sweep {
            count("sweep.values", s.values.len(), 1, 10_000)?;
            for &v in &s.values {
                finite("sweep.values", v, true, "finite")?;
            }
        }
        let mut names: Vec<&str> = self.variants.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) || names.iter().any(|n| n.is_empty()) {
            return Err(ConfigError::out_of_range("variant.name", &format!("{names:?}"), "distinct, non-empty names"));
        }
        Ok(())
    }

    /// The variants to run (one unnamed variant when the file has none).
    pub fn variant_list(&self) -> Vec<Variant> {
        if self.variants.is_empty() {
            vec![Variant { name: "default".into(), set: toml::Table::new() }]
        } else {
            self.variants.clone()
        }
    }
}
