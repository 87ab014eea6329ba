//! Model description, separate from its execution (as in Brian2): serde structs for
//! `models/*.toml`, `--set key.path=value` overrides and validation with errors that name the
//! field, the value and what is allowed.
//!
//! Every parameter of the model lives here with its unit in its name; no equation elsewhere in
//! the crate hides a number of its own.

pub mod brzosko;
pub mod brzosko_budget;
pub mod budget;
pub mod disk;
mod error;
pub(crate) mod overrides;
pub mod plasticity;
pub mod spiking;
pub mod synapses;

pub use error::{check, check_allowing_inf, fmt_num, reject_non_finite, ConfigError, INFINITE_ALLOWED};

/// Largest model, experiment or protocol file read (bytes): the shipped ones are under 20 KiB,
/// a resolved `experiment.toml` embeds its model texts; a larger file is refused before it is
/// parsed (a 100 MB array would take gigabytes and minutes to parse before any range check).
pub const MAX_INPUT_BYTES: u64 = 1 << 20;

/// The text of an input file: a regular file (a FIFO would block) of at most
/// [`MAX_INPUT_BYTES`], refused with its name, size and the limit otherwise.
pub fn read_input(path: &std::path::Path) -> Result<String, ConfigError> {
    let io = |e: std::io::Error| ConfigError::Io(format!("{}: {e}", path.display()));
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ConfigError::Io(format!("{}: not a regular file (a folder, a FIFO or a device)", path.display())));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(ConfigError::Io(format!(
            "{}: {} bytes is too large for a model, experiment or protocol file: allowed ≤ {MAX_INPUT_BYTES} bytes \
             (1 MiB)",
            path.display(),
            meta.len()
        )));
    }
    std::fs::read_to_string(path).map_err(io)
}
pub use overrides::apply_override;
pub use plasticity::RuleConfig;
pub use spiking::SpikingConfig;
pub use synapses::SynapseMonitorConfig;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which agent a model file describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The paper's rate-based reference model (docs/model.md §3).
    Rate,
    /// The spiking implementation (docs/model.md §4).
    Spiking,
    /// Brzosko et al. 2017 (docs/brzosko2017.md): its whole description is `[brzosko]`.
    Brzosko2017,
}

/// A complete model: the task, both cell populations, exploration, learning and recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    pub model: ModelSection,
    #[serde(default, skip_serializing_if = "is_default")]
    pub task: TaskConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub place_cells: PlaceCellConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub action_cells: ActionCellConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub exploration: ExplorationConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub theta: ThetaConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub learning: LearningConfig,
    #[serde(default, skip_serializing_if = "is_default")]
    pub navigation_map: NavigationMapConfig,
    pub recording: RecordingConfig,
    /// Present (and required) when `model.kind = "spiking"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spiking: Option<SpikingConfig>,
    /// Present (and required) when `model.kind = "brzosko2017"`, whose model file has none of
    /// the sections above but `[model]` and `[recording]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brzosko: Option<brzosko::BrzoskoConfig>,
}

/// A section left at its default: absent from the model file (only a `brzosko2017` model may
/// leave the 2003 model's sections out; [`check_sections`] refuses it elsewhere).
fn is_default<T: Default + PartialEq>(t: &T) -> bool {
    *t == T::default()
}

/// The 2003 model's sections, required by `rate` and `spiking` models, refused in others.
const SECTIONS_2003: [&str; 7] =
    ["task", "place_cells", "action_cells", "exploration", "theta", "learning", "navigation_map"];

/// The sections a model of its kind must have, and those it must not.
fn check_sections(doc: &toml::Value) -> Result<(), ConfigError> {
    let kind = doc.get("model").and_then(|m| m.get("kind")).and_then(|k| k.as_str());
    let has = |s: &str| doc.get(s).is_some();
    if kind == Some("brzosko2017") {
        if let Some(s) = SECTIONS_2003.iter().find(|s| has(s)) {
            return Err(ConfigError::Parse(format!(
                "[{s}] is not used by model.kind = \"brzosko2017\": its task, cells and rule are [brzosko.*] \
                 (docs/brzosko2017.md)"
            )));
        }
        if !has("brzosko") {
            return Err(ConfigError::Missing(
                "brzosko".into(),
                "model.kind = \"brzosko2017\" needs a [brzosko] section".into(),
            ));
        }
    } else if let Some(k) = kind.filter(|k| !matches!(*k, "rate" | "spiking")) {
        return Err(ConfigError::out_of_range(
            "model.kind",
            &format!("{k:?}"),
            "one of \"rate\", \"spiking\", \"brzosko2017\"",
        ));
    } else if kind.is_some() {
        if let Some(s) = SECTIONS_2003.iter().find(|s| !has(s)) {
            return Err(ConfigError::Parse(format!("missing field `{s}`")));
        }
        if has("brzosko") {
            return Err(ConfigError::Parse("[brzosko] belongs to model.kind = \"brzosko2017\" models".into()));
        }
    }
    Ok(())
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    pub kind: ModelKind,
    /// Free text shown in run files and tables.
    #[serde(default)]
    pub description: String,
}

/// docs/model.md §1: square arena, goal disc, fixed-length moves stopped by walls.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    pub arena_cm: f64,
    pub goal_x_cm: f64,
    pub goal_y_cm: f64,
    pub goal_radius_cm: f64,
    pub step_cm: f64,
    pub reward_goal: f64,
    pub reward_wall: f64,
    pub max_steps: usize,
}

/// Layout of place-cell centres.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaceCellLayout {
    /// `n_per_side`² centres at (i + ½)·spacing.
    #[default]
    Grid,
    /// `n_per_side`² centres drawn uniformly in the arena (from the run's own stream).
    Random,
}

/// docs/model.md §2: Gaussian place fields.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaceCellConfig {
    pub layout: PlaceCellLayout,
    pub n_per_side: usize,
    pub spacing_cm: f64,
    pub sigma_pc_cm: f64,
    /// Peak Poisson rate of the spiking model's place cells (Hz); unused by the rate model.
    pub rho_max_hz: f64,
}

/// Action cells: N_AC preferred directions φ_i = 2πi/N_AC and the generalisation width σ_AC.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionCellConfig {
    pub n_ac: usize,
    pub sigma_ac_deg: f64,
}

/// The ε-greedy schedule of the paper's section III.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplorationConfig {
    pub epsilon_0: f64,
    pub epsilon_max: f64,
    pub tau_epsilon_steps: f64,
    pub t_explore_steps: usize,
}

/// One action step is one theta cycle: an evaluation phase followed by a generalisation phase.
/// The rate model only uses the cycle length, to map τ_c onto its trace factor α.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThetaConfig {
    pub evaluation_ms: f64,
    pub generalisation_ms: f64,
}

impl ThetaConfig {
    /// T_cycle = evaluation + generalisation (ms).
    pub fn cycle_ms(&self) -> f64 {
        self.evaluation_ms + self.generalisation_ms
    }
}

/// TD learning shared by both models, and the eligibility trace's time constant.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningConfig {
    /// Discount factor γ ∈ [0, 1).
    pub gamma: f64,
    /// Learning rate η of the rate model; the spiking model scales it by its tag size.
    pub eta: f64,
    /// Eligibility-trace (tag) time constant τ_c (ms); 0 means no trace.
    /// The rate model's α = exp(−T_cycle/τ_c).
    pub tau_c_ms: f64,
    /// Reward delay D (ms, docs/model.md §9): the dopamine of a move is delivered D after its δ is
    /// known, while the agent keeps acting; 0 = at once (the default). Left out of the resolved
    /// model text when 0, so that run files and experiment folders of D = 0 stay as they were.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dopamine_delay_ms: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl LearningConfig {
    /// α = exp(−T_cycle/τ_c), 0 for τ_c = 0 (no trace).
    pub fn alpha(&self, cycle_ms: f64) -> f64 {
        if self.tau_c_ms <= 0.0 {
            0.0
        } else {
            (-cycle_ms / self.tau_c_ms).exp()
        }
    }
}

/// Sample grid of the navigation map (paper Fig. 2b).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationMapConfig {
    pub n_per_side: usize,
}

/// What a run file records besides its per-trial and per-step tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingConfig {
    /// Trials (1-based) after which the navigation map is stored under `/navigation_map/trial_K`.
    pub map_trials: Vec<usize>,
    /// Trials (1-based) whose spike rasters are recorded (spiking model only).
    #[serde(default)]
    pub spike_trials: Vec<usize>,
    /// Record spikes of every trial (overrides `spike_trials`).
    #[serde(default)]
    pub spike_all_trials: bool,
    /// gzip the spike datasets too (4–5× smaller rasters); off by default because libsonata's
    /// wheels are built with an HDF5 without gzip and cannot read them (h5py, h5dump can).
    #[serde(default)]
    pub gzip_spikes: bool,
    /// Synapse monitors (spiking model only): `[recording.synapses]`, `--record-synapses`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synapses: Option<SynapseMonitorConfig>,
}

impl RecordingConfig {
    /// Whether the spikes of trial `trial` (1-based) are recorded.
    pub fn records_spikes(&self, trial: usize) -> bool {
        self.spike_all_trials || self.spike_trials.contains(&trial)
    }
}

/// Keys that were replaced, with what replaced them: a model file (or `--set`) that still
/// names one is refused with this sentence rather than serde's bare "unknown field".
const RENAMED_KEYS: &[(&str, &str)] = &[(
    "spiking.pc_current_in_generalisation",
    "replaced by spiking.place_cells_in_generalisation = \"silent\" | \"spikes_without_current\" (was false) | \"current\" (was true)",
)];

/// What replaced the dotted key `key`, if it was renamed.
pub(crate) fn renamed_key(key: &str) -> Option<&'static str> {
    RENAMED_KEYS.iter().find(|(old, _)| *old == key).map(|(_, new)| *new)
}

/// Refuse a document that still uses a key of [`RENAMED_KEYS`], naming its replacement.
fn reject_renamed(doc: &toml::Value) -> Result<(), ConfigError> {
    for (old, new) in RENAMED_KEYS {
        let (section, key) = old.split_once('.').expect("dotted");
        if doc.get(section).and_then(|t| t.get(key)).is_some() {
            return Err(ConfigError::Parse(format!("{old}: {new}")));
        }
    }
    Ok(())
}

impl ModelConfig {
    /// Parse TOML text, apply `key.path=value` overrides, validate.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<Self, ConfigError> {
        let mut value: toml::Value = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        for o in overrides {
            apply_override(&mut value, o)?;
        }
        reject_non_finite(&value)?;
        reject_renamed(&value)?;
        check_sections(&value)?;
        let cfg: ModelConfig = value.try_into().map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read a model file and apply overrides.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let text = read_input(path)?;
        Self::from_toml_str(&text, overrides).map_err(|e| e.in_file(path))
    }

    /// The resolved model as TOML text, stored in every run file.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a validated model serialises")
    }

    /// "rate" or "spiking".
    pub fn kind_name(&self) -> &'static str {
        match self.model.kind {
            ModelKind::Rate => "rate",
            ModelKind::Spiking => "spiking",
            ModelKind::Brzosko2017 => "brzosko2017",
        }
    }

    /// Whether the model has spikes to record (`/spikes`, `--record-spikes`).
    pub fn has_spikes(&self) -> bool {
        self.spiking.is_some() || self.brzosko.is_some()
    }

    /// The longest trial in steps (a censored trial's latency): `task.max_steps`, or the
    /// timeout in 1 ms steps of a model that moves itself.
    pub fn trial_limit_steps(&self) -> usize {
        match &self.brzosko {
            Some(b) => b.task.timeout_ms,
            None => self.task.max_steps,
        }
    }

    /// The step task of the trial loop (random starts, an optimal latency per start), or `None`
    /// for a model that moves itself on its own task (its optimal latencies are recorded as 0).
    pub fn step_task(&self) -> Option<&TaskConfig> {
        self.brzosko.is_none().then_some(&self.task)
    }

    /// Check every value against its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        use error::check;
        if self.model.kind == ModelKind::Brzosko2017 {
            return self.validate_brzosko();
        }
        let t = &self.task;
        check("task.arena_cm", t.arena_cm, t.arena_cm > 0.0, "> 0")?;
        check(
            "task.goal_radius_cm",
            t.goal_radius_cm,
            t.goal_radius_cm > 0.0 && t.goal_radius_cm < t.arena_cm / 2.0,
            "in (0, arena_cm/2)",
        )?;
        check(
            "task.goal_x_cm",
            t.goal_x_cm,
            t.goal_x_cm >= 0.0 && t.goal_x_cm <= t.arena_cm,
            "inside the arena [0, arena_cm]",
        )?;
        check(
            "task.goal_y_cm",
            t.goal_y_cm,
            t.goal_y_cm >= 0.0 && t.goal_y_cm <= t.arena_cm,
            "inside the arena [0, arena_cm]",
        )?;
        check("task.step_cm", t.step_cm, t.step_cm > 0.0 && t.step_cm < t.arena_cm, "in (0, arena_cm)")?;
        // Latencies and step counts are stored as 32-bit counts (`/trials/*`): the longest
        // straight path, the arena's diagonal in steps, must be one.
        let diagonal_steps = t.arena_cm * std::f64::consts::SQRT_2 / t.step_cm;
        if diagonal_steps > u32::MAX as f64 {
            return Err(ConfigError::out_of_range(
                "task.arena_cm / task.step_cm",
                &format!(
                    "{} / {} ({diagonal_steps:.3e} steps across the diagonal)",
                    fmt_num(t.arena_cm),
                    fmt_num(t.step_cm)
                ),
                &format!(
                    "at most {} steps across the arena's diagonal (the optimal latency is a 32-bit count): a smaller \
                     task.arena_cm or a larger task.step_cm",
                    u32::MAX
                ),
            ));
        }
        check("task.reward_goal", t.reward_goal, t.reward_goal.is_finite(), "a finite number")?;
        check(
            "task.reward_wall",
            t.reward_wall,
            t.reward_wall.is_finite() && t.reward_wall <= 0.0,
            "≤ 0 (a punishment)",
        )?;
        check(
            "task.max_steps",
            t.max_steps as f64,
            t.max_steps >= 1 && t.max_steps <= u32::MAX as usize,
            &format!("in [1, {}] (latencies are 32-bit counts)", u32::MAX),
        )?;
        let p = &self.place_cells;
        check("place_cells.n_per_side", p.n_per_side as f64, p.n_per_side >= 1, "≥ 1")?;
        check("place_cells.spacing_cm", p.spacing_cm, p.spacing_cm > 0.0, "> 0")?;
        check("place_cells.sigma_pc_cm", p.sigma_pc_cm, p.sigma_pc_cm > 0.0, "> 0")?;
        check("place_cells.rho_max_hz", p.rho_max_hz, p.rho_max_hz > 0.0 && p.rho_max_hz <= 1000.0, "in (0, 1000]")?;
        let a = &self.action_cells;
        check("action_cells.n_ac", a.n_ac as f64, a.n_ac >= 3, "≥ 3")?;
        check(
            "action_cells.sigma_ac_deg",
            a.sigma_ac_deg,
            a.sigma_ac_deg > 0.0 && a.sigma_ac_deg <= 180.0,
            "in (0, 180]",
        )?;
        let e = &self.exploration;
        check("exploration.epsilon_0", e.epsilon_0, (0.0..=1.0).contains(&e.epsilon_0), "in [0, 1]")?;
        check(
            "exploration.epsilon_max",
            e.epsilon_max,
            (e.epsilon_0..=1.0).contains(&e.epsilon_max),
            "in [epsilon_0, 1]",
        )?;
        check("exploration.tau_epsilon_steps", e.tau_epsilon_steps, e.tau_epsilon_steps > 0.0, "> 0")?;
        let th = &self.theta;
        check("theta.evaluation_ms", th.evaluation_ms, th.evaluation_ms > 0.0, "> 0")?;
        check("theta.generalisation_ms", th.generalisation_ms, th.generalisation_ms > 0.0, "> 0")?;
        let l = &self.learning;
        check("learning.gamma", l.gamma, (0.0..1.0).contains(&l.gamma), "in [0, 1)")?;
        check("learning.eta", l.eta, l.eta > 0.0 && l.eta.is_finite(), "> 0")?;
        check("learning.tau_c_ms", l.tau_c_ms, l.tau_c_ms >= 0.0 && l.tau_c_ms.is_finite(), "≥ 0 (0 = no trace)")?;
        let d = l.dopamine_delay_ms;
        check("learning.dopamine_delay_ms", d, d >= 0.0 && d.is_finite(), "finite and ≥ 0 (0 = at once)")?;
        let m = &self.navigation_map;
        check("navigation_map.n_per_side", m.n_per_side as f64, m.n_per_side >= 1, "≥ 1")?;
        for (field, list) in [
            ("recording.map_trials", &self.recording.map_trials),
            ("recording.spike_trials", &self.recording.spike_trials),
        ] {
            for &k in list {
                check(field, k as f64, k >= 1, "trial numbers ≥ 1 (trials count from 1)")?;
            }
        }
        if let Some(m) = &self.recording.synapses {
            if self.model.kind != ModelKind::Spiking {
                return Err(ConfigError::out_of_range(
                    "recording.synapses",
                    "a table",
                    "only in spiking models (the rate model has no synapse objects)",
                ));
            }
            m.validate(self.action_cells.n_ac, self.place_cells.n_per_side * self.place_cells.n_per_side)?;
        }
        match (self.model.kind, &self.spiking) {
            (ModelKind::Spiking, None) => {
                return Err(ConfigError::Missing(
                    "spiking".into(),
                    "model.kind = \"spiking\" needs a [spiking] section".into(),
                ))
            }
            (ModelKind::Spiking, Some(s)) => s.validate(self)?,
            (ModelKind::Rate, _) | (ModelKind::Brzosko2017, _) => {}
        }
        Ok(())
    }

    /// A `brzosko2017` model: its `[brzosko]` section, and the recording it supports.
    fn validate_brzosko(&self) -> Result<(), ConfigError> {
        let b = self.brzosko.as_ref().ok_or_else(|| {
            ConfigError::Missing("brzosko".into(), "model.kind = \"brzosko2017\" needs a [brzosko] section".into())
        })?;
        b.validate()?;
        let r = &self.recording;
        if !r.map_trials.is_empty() {
            return Err(ConfigError::out_of_range(
                "recording.map_trials",
                &format!("{:?}", r.map_trials),
                "[] (a brzosko2017 model has no navigation map; its policy is /weights/final)",
            ));
        }
        if r.synapses.is_some() {
            return Err(ConfigError::out_of_range("recording.synapses", "a table", "only in spiking models"));
        }
        for &k in &r.spike_trials {
            error::check("recording.spike_trials", k as f64, k >= 1, "trial numbers ≥ 1 (trials count from 1)")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
