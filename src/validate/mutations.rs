//! The mutation table: broken spiking models that validation must tell from the shipped one.
//!
//! Each mutation changes the spiking model only and is validated against the rate model it
//! should still implement (the shipped model as a rate model, `super::validate_against`).
//! Where an existing model key expresses the break, the mutation is that `--set`; the one break
//! no key expresses (tags kept on a direct reward) is an [`AgentEdit`] on the spiking agent,
//! seen through the [`Agent`](crate::task::Agent) trait like every other validation read-out.

use super::figures::ValidationReport;
use super::plan::ValidationPlan;
use super::validate_against;
use crate::config::ModelConfig;
pub use crate::task::edit::{AgentEdit, Edited};
use anyhow::Result;

/// One broken model of the table.
#[derive(Debug, Clone, Copy)]
pub struct Mutation {
    pub name: &'static str,
    /// What is broken, in the words.
    pub what: &'static str,
    /// `--set` overrides of the spiking model (the rate twin keeps the shipped values).
    pub set: &'static [&'static str],
    pub edit: AgentEdit,
    /// κ frozen at the shipped model's: the mutated model's calibration is overridden by a flat
    /// bump at the shipped model's credit rate (`bump_credit_rate_hz`, computed from the shipped
    /// model when the row runs), which gives exactly the shipped κ, while `set` changes the bump
    /// or the pairing that κ should have followed.
    pub freeze_calibration: bool,
}

const NO_EDIT: AgentEdit = AgentEdit { keep_tags_on_direct_reward: false };

/// The table of issue 19, in its order.
pub const MUTATIONS: &[Mutation] = &[
    Mutation {
        name: "ring_off",
        what: "ring weights 0",
        set: &["spiking.ring_excitation_mv=0", "spiking.ring_inhibition_mv=0"],
        edit: NO_EDIT,
        freeze_calibration: false,
    },
    Mutation {
        // η_s = η/κ with the spiking model's η ×4, the twin's η unchanged: η_s ×4 exactly.
        name: "eta_s_x4",
        what: "η_s × 4 (a mis-normalised kernel)",
        set: &["learning.eta=0.12"],
        edit: NO_EDIT,
        freeze_calibration: false,
    },
    Mutation {
        // The cue (25 mV on the 16 mV bias: 41 mV, above the 20 mV rheobase) for the whole
        // 50 ms generalisation phase: the cue, not the ring, makes the bump.
        name: "cue_tonic",
        what: "the cue tonic and supra-rheobase for the whole phase",
        set: &["spiking.cue_ms=50"],
        edit: NO_EDIT,
        freeze_calibration: false,
    },
    Mutation {
        name: "analytic_readout",
        what: "Q̂ := Σ w r (analytic read-out)",
        set: &["spiking.readout=analytic"],
        edit: NO_EDIT,
        freeze_calibration: false,
    },
    Mutation {
        // The calibration frozen at the shipped model's while the ring's cue narrows to 10° and
        // turns into a burst (38 mV for 10 ms) with the ring off: the bump the calibration
        // assumed is gone, and the burst carries a fraction of its credit. (The shipped ring
        // sets its own width, so a narrower cue alone no longer changes the bump.)
        name: "calibration_frozen_cue_narrow",
        what: "the calibration frozen at the default while the bump changes (ring off, a 10° burst cue)",
        set: &[
            "spiking.cue_width_deg=10",
            "spiking.cue_mv=38",
            "spiking.cue_ms=10",
            "spiking.ring_excitation_mv=0",
            "spiking.ring_inhibition_mv=0",
        ],
        edit: NO_EDIT,
        freeze_calibration: true,
    },
    Mutation {
        // The same frozen calibration while τ_+ shortens to 5 ms: the bump's first spikes weigh
        // more than the shipped weighting assumed; τ_+ leaves the bump itself alone, so only the
        // calibration is broken.
        name: "calibration_frozen_tau_plus_5",
        what: "the calibration frozen at the default while τ_+ changes (5 ms)",
        set: &["spiking.tau_plus_ms=5"],
        edit: NO_EDIT,
        freeze_calibration: true,
    },
    Mutation {
        // δ̂ = R − Q̂(s, a^x): the TD error without its bootstrap term on the spiking side (the
        // twin keeps γ = 0.9). Tags, read-out and bump are untouched, so V1–V3 pass; only
        // learning can tell (value reaches only the goal's neighbourhood through the trace).
        name: "delta_without_bootstrap",
        what: "δ̂ without its bootstrap term γ Q̂(s', a^o) (γ = 0 on the spiking side)",
        set: &["learning.gamma=0"],
        edit: NO_EDIT,
        freeze_calibration: false,
    },
    Mutation {
        name: "tags_kept_on_direct_reward",
        what: "tags not cleared on direct reward",
        set: &[],
        edit: AgentEdit { keep_tags_on_direct_reward: true },
        freeze_calibration: false,
    },
];

/// The mutation called `name`.
pub fn by_name(name: &str) -> Option<&'static Mutation> {
    MUTATIONS.iter().find(|m| m.name == name)
}

/// Validate the shipped model `cfg` with `mutation` applied to its spiking side (with
/// `fail_fast`, only up to the first stage that fails).
pub fn validate_mutation(
    cfg: &ModelConfig,
    mutation: &Mutation,
    plan: &ValidationPlan,
    fail_fast: bool,
    progress: impl FnMut(&str),
) -> Result<ValidationReport> {
    let mut overrides: Vec<String> = mutation.set.iter().map(|s| s.to_string()).collect();
    if mutation.freeze_calibration {
        overrides.push(format!("spiking.calibration_bump_rate_override_hz={}", frozen_credit_rate_hz(cfg)));
    }
    let mutated = ModelConfig::from_toml_str(&cfg.to_toml_string(), &overrides)?;
    Ok(validate_against(&mutated, cfg, mutation.edit, plan, fail_fast, progress)?.0)
}

/// The shipped model's credit rate (Hz), the flat bump a frozen calibration takes.
pub fn frozen_credit_rate_hz(cfg: &ModelConfig) -> f64 {
    crate::spiking::calibration::Calibration::from_config(cfg).credit_rate_hz()
}

/// How a row is reproduced on the command line (`--set` overrides, or the edit's name).
pub fn how(cfg: &ModelConfig, m: &Mutation) -> String {
    if m.edit.keep_tags_on_direct_reward {
        return "`AgentEdit::keep_tags_on_direct_reward`".to_string();
    }
    let mut sets: Vec<String> = m.set.iter().map(|s| format!("`--set {s}`")).collect();
    if m.freeze_calibration {
        sets.push(format!("`--set spiking.calibration_bump_rate_override_hz={:.1}`", frozen_credit_rate_hz(cfg)));
    }
    sets.join(" ")
}

/// The figures a report fails (their keys).
pub fn failed_keys(report: &ValidationReport) -> Vec<String> {
    report.figures.iter().filter(|f| !f.passes()).map(|f| f.key.clone()).collect()
}

/// One row of the table: a model (the shipped one or a mutation) and its validation.
#[derive(Debug, Clone)]
pub struct MutationRow {
    pub name: String,
    pub what: String,
    /// How to reproduce it (`--set` overrides, or the edit's name).
    pub how: String,
    pub report: ValidationReport,
}

impl MutationRow {
    /// Whether V`k` (1–6) fails: any of its judged figures outside its tolerance; `None` when
    /// it was not run (a fail-fast row stops at its first failing stage).
    pub fn v_fails(&self, k: usize) -> Option<bool> {
        let prefix = format!("v{k}_");
        let mut of_v = self.report.figures.iter().filter(|f| f.key.starts_with(&prefix)).peekable();
        of_v.peek()?;
        Some(of_v.any(|f| !f.passes()))
    }
}

/// The shipped model (first row) and every mutation.
#[derive(Debug, Clone, Default)]
pub struct MutationTable {
    pub rows: Vec<MutationRow>,
}

impl MutationTable {
    /// The table as Markdown: per row V1–V6 pass or FAIL, and the failing figures.
    pub fn markdown(&self) -> String {
        let mut s = String::from("| model | how | V1 | V2 | V3 | V4 | V5 | V6 | failing figures |\n");
        s.push_str("|---|---|---|---|---|---|---|---|---|\n");
        for r in &self.rows {
            let marks: Vec<&str> = (1..=6)
                .map(|k| match r.v_fails(k) {
                    Some(true) => "**FAIL**",
                    Some(false) => "pass",
                    None => "not run",
                })
                .collect();
            let failed = failed_keys(&r.report);
            let missed: Vec<String> =
                r.report.figures.iter().filter(|f| f.meets_goal() == Some(false)).map(|f| f.key.clone()).collect();
            let mut failed = if failed.is_empty() { "—".to_string() } else { failed.join(", ") };
            if !missed.is_empty() {
                failed.push_str(&format!(" (goal not met: {})", missed.join(", ")));
            }
            s.push_str(&format!("| {} | {} | {} | {failed} |\n", r.what, r.how, marks.join(" | ")));
        }
        s
    }

    /// Every mutation fails at least one figure and the shipped model (row 0) none.
    pub fn tells_every_mutation(&self) -> bool {
        self.rows.first().is_some_and(|r| r.report.all_pass()) && self.rows[1..].iter().all(|r| !r.report.all_pass())
    }
}

/// The shipped model `cfg` and the mutations `names` (all when empty) through validation; with
/// `fail_fast` each mutation only up to its first failing stage (the shipped model always in
/// full).
pub fn mutation_table(
    cfg: &ModelConfig,
    names: &[String],
    plan: &ValidationPlan,
    fail_fast: bool,
    mut progress: impl FnMut(&str),
) -> Result<MutationTable> {
    let chosen: Vec<&Mutation> = if names.is_empty() {
        MUTATIONS.iter().collect()
    } else {
        names
            .iter()
            .map(|n| {
                by_name(n).ok_or_else(|| {
                    let known: Vec<&str> = MUTATIONS.iter().map(|m| m.name).collect();
                    anyhow::anyhow!("--mutation {n}: no such mutation (known: {})", known.join(", "))
                })
            })
            .collect::<Result<_>>()?
    };
    progress("shipped model");
    let shipped = super::validate(cfg, plan, |_| {})?.0;
    let mut table = MutationTable {
        rows: vec![MutationRow {
            name: "shipped".into(),
            what: "shipped model".into(),
            how: "—".into(),
            report: shipped,
        }],
    };
    for m in chosen {
        progress(&format!("mutation {}: {}", m.name, m.what));
        let how = how(cfg, m);
        let report = validate_mutation(cfg, m, plan, fail_fast, |_| {})?;
        table.rows.push(MutationRow { name: m.name.into(), what: m.what.into(), how, report });
    }
    Ok(table)
}
