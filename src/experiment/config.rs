//! Experiment files (`experiments/*.toml`): which models, which parameter points, how many
//! replicates and trials, what to record and how to report. Parsed with `deny_unknown_fields`
//! and validated with errors that name the field, the value and what is allowed, like model
//! files.
//!
//! Model paths that are not absolute are resolved against the *repository root*, taken to be
//! the parent of the folder that holds the experiment file (`experiments/fig2.toml` →
//! `./`), so experiment files name models as `models/rate.toml` wherever the command is run.
//!
//! ```text
//! name = "tau_sweep"                       # default: the file stem
//! description = "..."
//! models = ["models/rate.toml",            # a path, or a table:
//!           { name = "spiking_100hz", path = "models/spiking.toml",
//!             set = { "spiking.baseline_rate_hz" = 100.0 } },
//!           { name = "shadow", path = "models/spiking.toml", shadow = true }]
//! seed = 2003                              # replicate r runs with RunId(seed, r)
//! seeds = 20                               # replicates per model and point (--seeds)
//! trials = 30                              # trials per run (--trials)
//!
//! [set]                                    # fixed overrides for every model
//! task.max_steps = 2000
//!
//! [recording]                              # map_trials, spike_trials, spike_all_trials
//! map_trials = [10]
//!
//! [[axis]]                                 # one table per axis; points = Cartesian product
//! key = "learning.tau_c_ms"
//! values = [0.0, 448.142, 1949.6]
//! [[axis]]
//! key = "learning.eta"
//! from = 0.01                              # range form: `steps` values, ends included
//! to = 0.1
//! steps = 3
//! scale = "log"                            # or "linear" (default)
//!
//! [report]                                 # defaults shown
//! blocks = [[1, 3], [8, 12], [1, 20], [21, 30]]
//! criterion_window = 5
//! criterion_factor = 2.0
//!
//! [tune]                                   # optional: η chosen per cell (super::tune)
//! key = "learning.eta"
//! factors = [0.25, 0.5, 1.0, 2.0, 4.0]
//! selection_seeds = 6
//! ```
//!
//! [`Experiment::resolve`] reads every model file and embeds its text: the resolved experiment
//! is self-contained. It is stored in the output folder (`experiment.toml`) so that `merge`
//! and `--resume` know the plan without the original files, and so that a changed experiment
//! is detected instead of mixed into old results.

use super::tune::TuneOptions;
use crate::config::{check, ConfigError, ModelConfig};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Default trial blocks (1-based, inclusive) of the printed table and `/groups/block_*`:
/// the first trials, the paper's "around trial 10", the first 20 and trials 21–30 (docs/model.md §3).
pub const DEFAULT_BLOCKS: [[usize; 2]; 4] = [[1, 3], [8, 12], [1, 20], [21, 30]];
/// Default moving-window length (trials) of the learning criterion.
pub const DEFAULT_CRITERION_WINDOW: usize = 5;
/// Default criterion factor: the windowed mean latency must stay within this multiple of the
/// windowed mean optimal latency.
pub const DEFAULT_CRITERION_FACTOR: f64 = 2.0;

/// Most values one axis may have (a range's `steps`): every value is checked against every
/// model before a run starts, and a plan is held in memory.
pub const MAX_AXIS_VALUES: usize = 10_000;
/// Most runs one experiment may plan (models × points × seeds): split a larger sweep into
/// several experiments.
pub const MAX_RUNS: usize = 1_000_000;

/// An experiment file as written by hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name shown in tables; defaults to the file stem.
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Base experiment seed: replicate r of every model and point uses `RunId::new(seed, r)`.
    pub seed: u64,
    /// Number of replicates (seeds) per model and parameter point.
    pub seeds: usize,
    /// Trials per run.
    pub trials: usize,
    /// Fixed overrides for every model, named as `--set` names them. Dotted keys
    /// (`learning.eta = 0.03`) and quoted keys (`"learning.eta" = 0.03`) both work.
    #[serde(default)]
    pub set: toml::Table,
    #[serde(default)]
    pub recording: RecordingOptions,
    #[serde(default)]
    pub report: ReportOptions,
    /// Parameter axes; the points are their Cartesian product (first axis slowest).
    #[serde(default)]
    pub axis: Vec<Axis>,
    /// A model value chosen per cell on selection seeds ([`super::tune`]); absent: fixed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<TuneOptions>,
    /// Models: a path (`"models/rate.toml"`) or a table `{ path, name, set }`; the resolved
    /// form is `{ name, text, set }`.
    pub models: Vec<toml::Value>,
}

/// What every run file records, applied to every model as `recording.*` overrides.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingOptions {
    /// Trials after which the navigation map is stored (and its error summarised).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_trials: Option<Vec<usize>>,
    /// Trials whose spikes are recorded (spiking model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_trials: Option<Vec<usize>>,
    /// Record the spikes of every trial (spiking model; large).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_all_trials: Option<bool>,
}

/// How the summary reduces the runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportOptions {
    /// Trial blocks `[first, last]` (1-based, inclusive) of mean latency; blocks beyond the
    /// last trial are clipped to it, blocks starting after it dropped.
    #[serde(default = "default_blocks")]
    pub blocks: Vec<[usize; 2]>,
    /// Trials to criterion: the first trial k such that every window of `criterion_window`
    /// trials starting at k or later has mean latency ≤ `criterion_factor` × its mean optimal
    /// latency.
    #[serde(default = "default_window")]
    pub criterion_window: usize,
    #[serde(default = "default_factor")]
    pub criterion_factor: f64,
}

fn default_blocks() -> Vec<[usize; 2]> {
    DEFAULT_BLOCKS.to_vec()
}
fn default_window() -> usize {
    DEFAULT_CRITERION_WINDOW
}
fn default_factor() -> f64 {
    DEFAULT_CRITERION_FACTOR
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self { blocks: default_blocks(), criterion_window: default_window(), criterion_factor: default_factor() }
    }
}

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

/// A model of a resolved experiment: its name, its file text and its own fixed overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelEntry {
    /// Unique name within the experiment; used in run file names. Defaults to the file stem.
    #[serde(default)]
    pub name: String,
    /// Path of the model file (hand-written form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// The model file's text (resolved form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// Overrides for this model only (after the experiment's `set`).
    #[serde(default)]
    pub set: toml::Table,
    /// Run the rate model alongside (shadow mode, spiking models only; `/shadow/*` in each run
    /// file, as `spikenav run --shadow`). Left out of the resolved text when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub shadow: bool,
}

/// Command-line changes to an experiment file: `--seeds`, `--trials`, `--model`.
#[derive(Debug, Clone, Default)]
pub struct CliOverrides {
    pub seeds: Option<usize>,
    pub trials: Option<usize>,
    /// Keep only these models (by name); all when empty.
    pub models: Vec<String>,
    /// Axes added after the file's (`--axis`, [`super::inline`]).
    pub axes: Vec<Axis>,
}

/// The name of a hand-written model entry: its `name`, else its file stem.
fn entry_name(v: &toml::Value) -> String {
    let stem = |p: &str| Path::new(p).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    match v {
        toml::Value::String(p) => stem(p),
        toml::Value::Table(t) => match (t.get("name").and_then(|n| n.as_str()), t.get("path").and_then(|p| p.as_str()))
        {
            (Some(n), _) if !n.is_empty() => n.to_string(),
            (_, Some(p)) => stem(p),
            _ => String::new(),
        },
        _ => String::new(),
    }
}

/// A resolved, validated experiment: every model's text embedded.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    pub file: ExperimentFile,
    pub models: Vec<ModelEntry>,
}

/// An axis key as the dotted path it names: each part trimmed (and unquoted), so
/// `" learning.eta"`, `"learning . eta"` and `learning.eta` are one key (the duplicate check
/// and the summary see the same name); an empty part is an error.
fn normalise_key(key: &str) -> Result<String, String> {
    let parts: Vec<&str> = key.split('.').map(|p| p.trim().trim_matches('"').trim()).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("{key:?} is not a dotted key path such as \"learning.eta\""));
    }
    Ok(parts.join("."))
}

/// Flatten a (possibly nested) table of overrides into `key.path=value` assignments.
pub fn flatten_overrides(table: &toml::Table) -> Vec<String> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(sub) => walk(&key, sub, out),
                other => out.push(format!("{key}={other}")),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

impl Experiment {
    /// Read an experiment file, resolve and embed its models, apply `--seeds` / `--trials`.
    /// `only` keeps just the named models (all when empty), before their files are read.
    pub fn load(path: &Path, cli: &CliOverrides) -> Result<Self, ConfigError> {
        let text = crate::config::read_input(path)?;
        let mut file = if super::inline::is_model_file(&text) {
            super::inline::experiment_of_model(path)?
        } else {
            parse_experiment(&text).map_err(|e| e.in_file(path))?
        };
        file.axis.extend(cli.axes.iter().cloned());
        if file.name.is_empty() {
            file.name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        }
        file.seeds = cli.seeds.unwrap_or(file.seeds);
        file.trials = cli.trials.unwrap_or(file.trials);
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
            t.validate(f.seeds, f.models.len() * n_points)?;
            if f.axis.iter().any(|a| a.key == t.key) {
                return Err(ConfigError::out_of_range("tune.key", &t.key, "a key that is not also an axis"));
            }
            let selection = (f.models.len() * n_points * t.factors.len()) as f64 * t.selection_seeds as f64;
            check(
                "tune.selection_seeds",
                t.selection_seeds as f64,
                selection <= MAX_RUNS as f64,
                &format!("at most {MAX_RUNS} selection runs (models × points × factors × selection_seeds)"),
            )?;
            runs += selection;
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
    pub fn stage(&self, stage: super::tune::Stage, chosen_factors: Vec<f64>) -> Self {
        let mut exp = self.clone();
        let t = exp.file.tune.as_mut().expect("a tuned experiment");
        t.stage = Some(stage);
        t.chosen_factors = chosen_factors;
        exp
    }

    /// The resolved experiment as TOML text (stored in the output folder).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&self.file).expect("a resolved experiment serialises")
    }
}

/// Parse experiment text: TOML syntax, then the refusal of NaN/±inf anywhere in it (the same
/// deserialisation-level rule as model files), then the structs.
fn parse_experiment(text: &str) -> Result<ExperimentFile, ConfigError> {
    let doc: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
    let doc = toml::Value::Table(doc);
    crate::config::reject_non_finite(&doc)?;
    // From the document, not the text: serde's errors then end "in `report.blocks`", naming
    // the key (the text parser's errors point at a line and column instead).
    doc.try_into().map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))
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

/// The repository root for an experiment file: the parent of the folder that holds it.
pub fn repo_root(experiment_path: &Path) -> PathBuf {
    let dir = experiment_path.parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    dir.join("..")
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

    #[test]
    fn nested_and_quoted_overrides_flatten_alike() {
        let t: toml::Table = toml::from_str("learning.eta = 0.1\n\"task.max_steps\" = 5").unwrap();
        assert_eq!(flatten_overrides(&t), vec!["learning.eta=0.1".to_string(), "task.max_steps=5".to_string()]);
    }
}
