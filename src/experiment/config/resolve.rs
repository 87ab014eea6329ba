//! Resolving an experiment: its model files read and embedded, every override, axis value and
//! `[tune]` key checked against every model before a run starts, and the model configuration
//! of a run built from the experiment (docs in [`super`]).

use super::axis::normalise_key;
use super::{
    entry_name, flatten_overrides, parse_experiment, repo_root, CliOverrides, ExperimentFile, ModelEntry, MAX_RUNS,
};
use crate::config::{check, ConfigError, ModelConfig};
use std::path::Path;

/// A resolved, validated experiment: every model's text embedded.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    pub file: ExperimentFile,
    pub models: Vec<ModelEntry>,
}

impl Experiment {
    /// Read an experiment file, resolve and embed its models, apply `--seeds` / `--trials`.
    /// `only` keeps just the named models (all when empty), before their files are read.
    pub fn load(path: &Path, cli: &CliOverrides) -> Result<Self, ConfigError> {
        let text = crate::config::read_input(path)?;
        let mut file = if crate::experiment::inline::is_model_file(&text) {
            crate::experiment::inline::experiment_of_model(path)?
        } else {
            parse_experiment(&text).map_err(|e| e.in_file(path))?
        };
        file.axis.extend(cli.axes.iter().cloned());
        if file.name.is_empty() {
            file.name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        }
        file.seeds = cli.seeds.unwrap_or(file.seeds);
        file.trials = cli.trials.unwrap_or(file.trials);
        if cli.fixed_eta {
            file.tune = None;
        }
        if !cli.models.is_empty() {
            let names: Vec<String> = file.models.iter().map(entry_name).collect();
            for want in &cli.models {
                if !names.contains(want) {
                    return Err(ConfigError::out_of_range(
                        "--model",
                        want,
                        &format!("one of the experiment's models {names:?}"),
                    )
                    .in_file(path));
                }
            }
            file.models.retain(|v| cli.models.contains(&entry_name(v)));
        }
        Self::resolve(file, &repo_root(path)).map_err(|e| e.in_file(path))
    }

    /// Parse a resolved experiment (the `experiment.toml` of an output folder).
    pub fn from_resolved_str(text: &str) -> Result<Self, ConfigError> {
        Self::resolve(parse_experiment(text)?, Path::new("."))
    }

    /// Resolve model entries (reading model files relative to `root`) and validate.
    pub fn resolve(mut file: ExperimentFile, root: &Path) -> Result<Self, ConfigError> {
        for (i, a) in file.axis.iter_mut().enumerate() {
            a.key = normalise_key(&a.key).map_err(|e| ConfigError::Parse(format!("axis[{i}].key: {e}")))?;
        }
        let mut models = Vec::with_capacity(file.models.len());
        for (i, v) in file.models.iter().enumerate() {
            let field = format!("models[{i}]");
            let mut entry = match v {
                toml::Value::String(p) => ModelEntry {
                    name: String::new(),
                    path: Some(p.clone()),
                    text: None,
                    set: toml::Table::new(),
                    shadow: false,
                },
                toml::Value::Table(_) => {
                    v.clone().try_into().map_err(|e: toml::de::Error| ConfigError::Parse(format!("{field}: {e}")))?
                }
                other => {
                    return Err(ConfigError::out_of_range(
                        &field,
                        &other.to_string(),
                        "a model path or a table { path, name, set }",
                    ))
                }
            };
            match (&entry.path, &entry.text) {
                (Some(p), None) => {
                    let full = root.join(p);
                    let text = crate::config::read_input(&full)
                        .map_err(|e| ConfigError::Io(format!("{field} = {p:?}: reading {e}")))?;
                    if entry.name.is_empty() {
                        entry.name =
                            Path::new(p).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    }
                    entry.text = Some(text);
                    entry.path = None;
                }
                (None, Some(_)) => {}
                _ => return Err(ConfigError::Parse(format!("{field}: give exactly one of `path` and `text`"))),
            }
            if entry.name.is_empty() || !entry.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
                return Err(ConfigError::out_of_range(
                    &format!("{field}.name"),
                    &format!("{:?}", entry.name),
                    "letters, digits, - and _ (it names run files)",
                ));
            }
            if models.iter().any(|m: &ModelEntry| m.name == entry.name) {
                return Err(ConfigError::out_of_range(
                    &format!("{field}.name"),
                    &format!("{:?}", entry.name),
                    "a name no other model of the experiment has",
                ));
            }
            models.push(entry);
        }
        file.models = models.iter().map(|m| toml::Value::try_from(m).expect("a model entry serialises")).collect();
        let exp = Experiment { file, models };
        exp.validate()?;
        Ok(exp)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let f = &self.file;
        check("models", f.models.len() as f64, !f.models.is_empty(), "at least one model")?;
        check("seeds", f.seeds as f64, f.seeds >= 1, "≥ 1")?;
        check("trials", f.trials as f64, f.trials >= 1, "≥ 1")?;
        let r = &f.report;
        check("report.criterion_window", r.criterion_window as f64, r.criterion_window >= 1, "≥ 1")?;
        check(
            "report.criterion_factor",
            r.criterion_factor,
            r.criterion_factor > 0.0 && r.criterion_factor.is_finite(),
            "> 0",
        )?;
        for b in &r.blocks {
            if b[0] < 1 || b[1] < b[0] {
                return Err(ConfigError::out_of_range(
                    "report.blocks",
                    &format!("{b:?}"),
                    "[first, last] with 1 ≤ first ≤ last",
                ));
            }
        }
        let mut runs = (f.models.len() as f64) * f.seeds as f64;
        let mut n_points = 1usize;
        for (i, a) in f.axis.iter().enumerate() {
            if f.axis[..i].iter().any(|b| b.key == a.key) {
                return Err(ConfigError::out_of_range("axis.key", &a.key, "each key on one axis only"));
            }
            let n = a.points().map_err(|e| ConfigError::Parse(format!("axis[{i}]: {e}")))?.len();
            runs *= n as f64;
            n_points *= n;
        }
        if let Some(t) = &f.tune {
            // The stages' sizes first: a huge count is named as such, not as the run-index
            // range it would overflow.
            let per_seed = (f.models.len() * n_points * t.factors.len()) as f64;
            let (selection, holdout) = (per_seed * t.selection_seeds as f64, per_seed * t.holdout_seeds as f64);
            check(
                "tune.selection_seeds",
                t.selection_seeds as f64,
                selection <= MAX_RUNS as f64,
                &format!("at most {MAX_RUNS} selection runs (models × points × factors × selection_seeds)"),
            )?;
            check(
                "tune.holdout_seeds",
                t.holdout_seeds as f64,
                holdout <= MAX_RUNS as f64,
                &format!("at most {MAX_RUNS} held-back runs (models × points × factors × holdout_seeds)"),
            )?;
            t.validate(f.seeds, f.models.len() * n_points)?;
            if f.axis.iter().any(|a| a.key == t.key) {
                return Err(ConfigError::out_of_range("tune.key", &t.key, "a key that is not also an axis"));
            }
            runs += selection + holdout;
            for m in &self.models {
                self.model_config_scaled(m, &[], Some(1.0))
                    .map_err(|e| ConfigError::Parse(format!("tune.key = {:?} on model `{}`: {e}", t.key, m.name)))?;
            }
        }
        check(
            "seeds",
            f.seeds as f64,
            runs <= MAX_RUNS as f64,
            &format!(
                "at most {MAX_RUNS} runs per experiment (models × axis points × seeds = {}); split the sweep",
                crate::config::fmt_num(runs)
            ),
        )?;
        // Every model must accept every fixed override and every axis value: a typo in a key
        // is an error here, before any run starts.
        for (k, m) in self.models.iter().enumerate() {
            for (i, a) in f.axis.iter().enumerate() {
                let form = if a.values.is_some() { "values" } else { "point" };
                for (j, v) in a.points()?.into_iter().enumerate() {
                    self.model_config(m, &[(a.key.clone(), v.clone())]).map_err(|e| {
                        ConfigError::Parse(format!(
                            "axis[{i}].{form}[{j}] (key = {:?}, value {v}) on model `{}`: {e}",
                            a.key, m.name
                        ))
                    })?;
                }
            }
            let cfg = self.model_config(m, &[]).map_err(|e| ConfigError::Parse(format!("model `{}`: {e}", m.name)))?;
            if m.shadow && cfg.model.kind != crate::config::ModelKind::Spiking {
                return Err(ConfigError::out_of_range(
                    &format!("models[{k}].shadow (model `{}`)", m.name),
                    "true",
                    &format!(
                        "only on spiking models (shadow mode runs the rate model alongside); this is a {} model",
                        cfg.kind_name()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Overrides for model `m` at a point: the experiment's `set`, the model's own `set`,
    /// then the point's axis values (later ones win).
    pub fn overrides(&self, m: &ModelEntry, point: &[(String, toml::Value)]) -> Vec<String> {
        let mut o = flatten_overrides(&self.file.set);
        o.extend(flatten_overrides(&m.set));
        o.extend(point.iter().map(|(k, v)| format!("{k}={v}")));
        o
    }

    /// The validated model configuration of model `m` at a point. The experiment's
    /// `[recording]` options are set on the parsed model last (they win over any `set`), not
    /// as overrides: a model file may omit the optional `recording.spike_*` keys, which
    /// `--set`-style overrides refuse to create.
    pub fn model_config(&self, m: &ModelEntry, point: &[(String, toml::Value)]) -> Result<ModelConfig, ConfigError> {
        let text = m.text.as_deref().unwrap_or_default();
        let mut cfg = ModelConfig::from_toml_str(text, &self.overrides(m, point))?;
        let rec = &self.file.recording;
        if let Some(v) = &rec.map_trials {
            cfg.recording.map_trials.clone_from(v);
        }
        if let Some(v) = &rec.spike_trials {
            cfg.recording.spike_trials.clone_from(v);
        }
        if let Some(v) = rec.spike_all_trials {
            cfg.recording.spike_all_trials = v;
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// [`Self::model_config`] with the tuned key (`[tune] key`) set to `factor` × its value in
    /// that configuration; `None`: unchanged.
    pub fn model_config_scaled(
        &self,
        m: &ModelEntry,
        point: &[(String, toml::Value)],
        factor: Option<f64>,
    ) -> Result<ModelConfig, ConfigError> {
        let cfg = self.model_config(m, point)?;
        let (Some(factor), Some(t)) = (factor, &self.file.tune) else { return Ok(cfg) };
        let base = tuned_value(&cfg, &t.key)?;
        let mut point = point.to_vec();
        point.push((t.key.clone(), toml::Value::Float(base * factor)));
        self.model_config(m, &point)
    }

    /// The same experiment as the given stage of its `[tune]` (with the chosen factors for the
    /// report stage).
    pub fn stage(&self, stage: crate::experiment::tune::Stage, chosen_factors: Vec<f64>) -> Self {
        let mut exp = self.clone();
        let t = exp.file.tune.as_mut().expect("a tuned experiment");
        t.stage = Some(stage);
        t.chosen_factors = chosen_factors;
        // The held-back check is a stage of its own (`holdout_stage`): a selection or report
        // folder stores the text it had before the check existed.
        t.holdout_seeds = 0;
        t.holdout_first_run_index = crate::experiment::tune::DEFAULT_HOLDOUT_FIRST_RUN_INDEX;
        exp
    }

    /// The held-back check of a tuned experiment as its own selection-stage experiment
    /// (`DIR/holdout`; [`crate::experiment::tune`]), `None` without `holdout_seeds`.
    pub fn holdout_stage(&self) -> Option<Self> {
        let h = self.file.tune.as_ref()?.holdout_as_selection()?;
        let mut exp = self.clone();
        exp.file.tune = Some(h);
        Some(exp)
    }

    /// The experiment with `[tune] switch_margin_se` at its default: what its runs are, whatever
    /// margin reads the selection (the digest's input, and what a folder's stored experiment is
    /// compared by when only the margin changed: `experiment::folder`).
    pub fn runs_identity(&self) -> Self {
        let mut e = self.clone();
        if let Some(t) = e.file.tune.as_mut() {
            t.switch_margin_se = crate::experiment::tune::DEFAULT_SWITCH_MARGIN_SE;
        }
        e
    }

    /// The digest a run file of this experiment stores (`/@experiment_digest`): of its TOML
    /// text with `seeds` left out, since a run does not depend on how many replicates there are
    /// and a folder grown by `--resume --seeds N` (`experiment::grow`) keeps its runs; and with
    /// `[tune] switch_margin_se` at its default, since the margin is how the selection's runs are
    /// read, not what any run is (the report's runs follow `chosen_factors`, which stays in):
    /// a selection read again with another margin keeps its runs.
    pub fn digest(&self) -> String {
        let mut e = self.runs_identity().file;
        e.seeds = 0;
        crate::record::h5::text_digest(&toml::to_string(&e).expect("a resolved experiment serialises"))
    }

    /// The resolved experiment as TOML text (stored in the output folder).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&self.file).expect("a resolved experiment serialises")
    }
}

/// The numeric value of a dotted model key (`learning.eta`) in a configuration.
pub fn tuned_value(cfg: &ModelConfig, key: &str) -> Result<f64, ConfigError> {
    let doc: toml::Value = toml::from_str(&cfg.to_toml_string()).map_err(|e| ConfigError::Parse(e.to_string()))?;
    let v = key.split('.').try_fold(&doc, |v, k| v.get(k));
    match v {
        Some(toml::Value::Float(x)) => Ok(*x),
        Some(toml::Value::Integer(i)) => Ok(*i as f64),
        other => Err(ConfigError::out_of_range(
            "tune.key",
            key,
            &format!("a numeric model key (found {})", other.map_or("nothing".into(), |v| v.to_string())),
        )),
    }
}
