//! Parameter axes of an experiment: a list of values or a range, and the dotted key each
//! names ([`super`] holds the rest of the file format).

use crate::config::{check, ConfigError};
use serde::{Deserialize, Serialize};

/// Most values one axis may have (a range's `steps`): every value is checked against every
/// model before a run starts, and a plan is held in memory.
pub const MAX_AXIS_VALUES: usize = 10_000;

/// One parameter axis: a model key and either a list of values or a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Model key as `--set` names it, e.g. `learning.tau_c_ms`.
    pub key: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// Range form: `steps` values from `from` to `to` inclusive, spaced by `scale`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<Scale>,
}

/// Spacing of a range axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    Linear,
    Log,
}

impl Axis {
    /// The axis' values in order.
    pub fn points(&self) -> Result<Vec<toml::Value>, ConfigError> {
        let field = format!("axis `{}`", self.key);
        let range = (self.from, self.to, self.steps);
        match (&self.values, range) {
            (Some(v), (None, None, None)) => {
                if v.is_empty() {
                    return Err(ConfigError::out_of_range(&format!("{field}.values"), "[]", "a non-empty list"));
                }
                check(
                    &format!("{field}.values"),
                    v.len() as f64,
                    v.len() <= MAX_AXIS_VALUES,
                    &format!("at most {MAX_AXIS_VALUES} values"),
                )?;
                for x in v {
                    if x.is_table() || x.is_array() {
                        return Err(ConfigError::out_of_range(
                            &format!("{field}.values"),
                            &x.to_string(),
                            "scalar values",
                        ));
                    }
                }
                Ok(v.clone())
            }
            (None, (Some(from), Some(to), Some(steps))) => {
                check(&format!("{field}.steps"), steps as f64, steps >= 2, "≥ 2")?;
                check(
                    &format!("{field}.steps"),
                    steps as f64,
                    steps <= MAX_AXIS_VALUES,
                    &format!("≤ {MAX_AXIS_VALUES} (values per axis)"),
                )?;
                let scale = self.scale.unwrap_or(Scale::Linear);
                if scale == Scale::Log {
                    check(
                        &format!("{field}.from"),
                        from.min(to),
                        from > 0.0 && to > 0.0,
                        "> 0 (with scale = \"log\", both ends)",
                    )?;
                }
                if scale == Scale::Linear && !(to - from).is_finite() {
                    return Err(ConfigError::out_of_range(
                        &format!("{field}.to − {field}.from"),
                        &format!("{} − {}", crate::config::fmt_num(to), crate::config::fmt_num(from)),
                        &format!("a finite width (|to − from| ≤ {:e}); the points between would overflow", f64::MAX),
                    ));
                }
                let last = (steps - 1) as f64;
                Ok((0..steps)
                    .map(|i| {
                        let f = i as f64 / last;
                        let x = match scale {
                            Scale::Linear => from + f * (to - from),
                            Scale::Log => (from.ln() + f * (to.ln() - from.ln())).exp(),
                        };
                        toml::Value::Float(x)
                    })
                    .collect())
            }
            _ => Err(ConfigError::Parse(format!(
                "{field}: give either `values = [...]` or all of `from`, `to`, `steps` (optionally `scale`)"
            ))),
        }
    }
}

/// An axis key as the dotted path it names: each part trimmed (and unquoted), so
/// `" learning.eta"`, `"learning . eta"` and `learning.eta` are one key (the duplicate check
/// and the summary see the same name); an empty part is an error.
pub(super) fn normalise_key(key: &str) -> Result<String, String> {
    let parts: Vec<&str> = key.split('.').map(|p| p.trim().trim_matches('"').trim()).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("{key:?} is not a dotted key path such as \"learning.eta\""));
    }
    Ok(parts.join("."))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(text: &str) -> Axis {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn ranges_include_both_ends() {
        let lin = axis("key = \"learning.eta\"\nfrom = 0.0\nto = 1.0\nsteps = 5").points().unwrap();
        assert_eq!(lin, [0.0, 0.25, 0.5, 0.75, 1.0].map(toml::Value::Float).to_vec());
        let log = axis("key = \"learning.eta\"\nfrom = 0.01\nto = 1.0\nsteps = 3\nscale = \"log\"").points().unwrap();
        let xs: Vec<f64> = log.iter().map(|v| v.as_float().unwrap()).collect();
        assert!((xs[0] - 0.01).abs() < 1e-15 && (xs[1] - 0.1).abs() < 1e-12 && (xs[2] - 1.0).abs() < 1e-12, "{xs:?}");
        assert!(axis("key = \"x\"\nfrom = 0.0\nto = 1.0\nsteps = 3\nscale = \"log\"").points().is_err());
    }
}
