//! Sweeps from the command line, without writing an experiment file:
//!
//! - `--axis KEY=V1,V2,…` adds an axis to the experiment (`spikenav experiment
//!   experiments/fig2.toml --axis learning.tau_c_ms=100,448,949 --out DIR`); its values are
//!   TOML values (numbers, `true`, quoted strings), checked as an axis of the file is;
//! - a model file in place of the experiment file makes a one-model experiment of it
//!   (`spikenav experiment models/rate.toml --axis learning.gamma=0.8,0.9 --seeds 5 --out DIR`),
//!   named after the file, with [`MODEL_SEED`], [`MODEL_SEEDS`] and [`MODEL_TRIALS`] unless
//!   `--seeds` / `--trials` say otherwise, and the default report.
//!
//! The resolved experiment (`DIR/experiment.toml`) holds the axes like any other, so
//! `--resume`, shards and `merge` work as for a file.

use super::config::{Axis, ExperimentFile};
use crate::config::ConfigError;
use std::path::Path;

/// Base seed of an experiment made of a model file.
pub const MODEL_SEED: u64 = 1;
/// Seeds of an experiment made of a model file, without `--seeds`.
pub const MODEL_SEEDS: usize = 5;
/// Trials per run of an experiment made of a model file, without `--trials` (as `spikenav run`).
pub const MODEL_TRIALS: usize = 50;

/// `KEY=V1,V2,…` as an axis: [`axis_of_literals`] of the key and the comma-separated values.
pub fn parse_axis(spec: &str) -> Result<Axis, ConfigError> {
    let bad =
        |why: &str| ConfigError::Parse(format!("--axis {spec}: {why}, e.g. --axis learning.tau_c_ms=100,448,949"));
    let (key, values) = spec.split_once('=').ok_or_else(|| bad("expected KEY=V1,V2,…"))?;
    let values: Vec<&str> = values.split(',').collect();
    axis_of_literals(key, &values).map_err(|e| bad(&e.to_string()))
}

/// The axis `key` over `values`, each a TOML literal (`100`, `true`, `"silent"`): what
/// `--axis KEY=V1,V2,…` and the Python package's `experiment(..., axes={KEY: [V1, V2]})` add.
/// Only the literals are checked here; the key and the values are checked against every model
/// when the experiment is resolved, as an axis of the file is.
pub fn axis_of_literals(key: &str, values: &[&str]) -> Result<Axis, ConfigError> {
    let key = key.trim();
    let values: Vec<toml::Value> = values
        .iter()
        .map(|v| {
            let v = v.trim();
            crate::config::overrides::toml_value(v).ok_or_else(|| {
                ConfigError::out_of_range(&format!("axis `{key}`"), v, "a number, boolean or quoted string")
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(Axis { key: key.into(), values: Some(values), from: None, to: None, steps: None, scale: None })
}

/// Whether `text` is a model file (it has a `[model]` table) rather than an experiment file.
pub fn is_model_file(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.get("model").is_some_and(|m| m.is_table()))
}

/// The one-model experiment of the model file `path` (see the module docs).
pub fn experiment_of_model(path: &Path) -> Result<ExperimentFile, ConfigError> {
    let abs = std::fs::canonicalize(path).map_err(|e| ConfigError::Parse(format!("{}: {e}", path.display())))?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let text = format!(
        "name = {}\nmodels = [{}]\nseed = {MODEL_SEED}\nseeds = {MODEL_SEEDS}\ntrials = {MODEL_TRIALS}\n",
        toml::Value::String(name),
        toml::Value::String(abs.display().to_string())
    );
    toml::from_str(&text).map_err(|e| ConfigError::Parse(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_inline_axis_is_the_axis_a_file_would_hold() {
        let a = parse_axis("learning.tau_c_ms=100, 448,949.5").unwrap();
        let file: Axis = toml::from_str("key = \"learning.tau_c_ms\"\nvalues = [100, 448, 949.5]").unwrap();
        assert_eq!(format!("{a:?}"), format!("{file:?}"));
        assert!(parse_axis("learning.gamma").unwrap_err().to_string().contains("expected KEY=V1,V2"));
        let e = parse_axis("learning.gamma=0.8,[").unwrap_err().to_string();
        assert!(
            e.contains("--axis learning.gamma=0.8,[") && e.contains("axis `learning.gamma` = [ is out of range"),
            "{e}"
        );
        let e = axis_of_literals("learning.gamma", &["0.8", "nope"]).unwrap_err().to_string();
        assert!(e.contains("axis `learning.gamma` = nope") && e.contains("a number, boolean or quoted string"), "{e}");
    }

    #[test]
    fn model_files_are_told_from_experiment_files() {
        assert!(is_model_file("[model]\nkind = \"rate\"\n"));
        assert!(!is_model_file("name = \"x\"\nmodels = [\"models/rate.toml\"]\n"));
    }
}
