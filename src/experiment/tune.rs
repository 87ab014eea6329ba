//! `[tune]`: a model value (the learning rate) chosen per grid cell instead of held fixed
//! (docs/model.md §4: comparisons across τ_c, kernels, delays or models are made at each condition's own
//! best learning rate, chosen on selection seeds and reported on separate seeds).
//!
//! ```text
//! [tune]
//! key = "learning.eta"                 # a numeric model key
//! factors = [0.25, 0.5, 1.0, 2.0, 4.0] # candidates: the model's value at the cell × each factor
//! selection_seeds = 6                  # replicates per candidate in the selection stage
//! selection_first_run_index = 1000     # selection replicate r runs as RunId(seed, 1000 + r)
//! ```
//!
//! A tuned experiment runs in two stages, each an ordinary experiment folder (resumable and
//! shard-able like any other, determinism per (seed, run index) as everywhere):
//! - `DIR/selection`: every model × grid point × candidate × selection replicate, on run
//!   indices from `selection_first_run_index` on (disjoint from the report's 0..seeds);
//! - `DIR/report`: every model × grid point × report replicate with the chosen factor, the one
//!   with the fewest mean trials to criterion on the selection seeds (not reached counted as
//!   trials + 1; a tie goes to the factor nearest 1, then the smaller). Choosing and reporting
//!   on the same seeds would flatter every cell.
//!
//! `DIR/report/summary.h5` is the experiment's summary, with the selection table and the
//! chosen value per cell under `/tune` ([`super::summary`]); `DIR/selection/summary.h5` is the
//! selection stage's own summary (one group per candidate). Without `[tune]` the model's value
//! is used everywhere: a fixed-η comparison, which the printed table says.

use crate::config::{check, ConfigError};
use serde::{Deserialize, Serialize};

/// Folder of the selection stage inside a tuned experiment's output folder.
pub const SELECTION_DIR: &str = "selection";
/// Folder of the report stage inside a tuned experiment's output folder.
pub const REPORT_DIR: &str = "report";

/// The `[tune]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneOptions {
    /// Model key as `--set` names it (numeric), e.g. `learning.eta`.
    pub key: String,
    /// Candidate values as multiples of the model's value of `key` at each cell.
    pub factors: Vec<f64>,
    /// Replicates per candidate in the selection stage.
    pub selection_seeds: usize,
    /// Run index of selection replicate 0 (replicate r runs as `RunId(seed, first + r)`); must be
    /// ≥ the experiment's `seeds`, so that no selection run shares a stream with a report run.
    #[serde(default = "default_first_run_index")]
    pub selection_first_run_index: u64,
    /// Which stage this (derived) experiment is; written by spikenav into `DIR/selection` and
    /// `DIR/report`, absent in a hand-written file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage: Option<Stage>,
    /// Report stage: the chosen factor per (model, point), models slowest.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub chosen_factors: Vec<f64>,
}

/// A stage of a tuned experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Selection,
    Report,
}

/// Default [`TuneOptions::selection_first_run_index`].
pub const DEFAULT_SELECTION_FIRST_RUN_INDEX: u64 = 1000;

fn default_first_run_index() -> u64 {
    DEFAULT_SELECTION_FIRST_RUN_INDEX
}

impl TuneOptions {
    /// Range checks; `seeds` is the report's number of replicates, `cells` models × points.
    pub fn validate(&self, seeds: usize, cells: usize) -> Result<(), ConfigError> {
        check("tune.factors", self.factors.len() as f64, !self.factors.is_empty(), "a non-empty list")?;
        for &f in &self.factors {
            check("tune.factors", f, f > 0.0 && f.is_finite(), "factors > 0, finite")?;
        }
        check("tune.selection_seeds", self.selection_seeds as f64, self.selection_seeds >= 1, "≥ 1")?;
        check(
            "tune.selection_first_run_index",
            self.selection_first_run_index as f64,
            self.selection_first_run_index >= seeds as u64,
            &format!("≥ seeds = {seeds} (selection and report replicates on disjoint run indices)"),
        )?;
        match self.stage {
            Some(Stage::Report) => check(
                "tune.chosen_factors",
                self.chosen_factors.len() as f64,
                self.chosen_factors.len() == cells && self.chosen_factors.iter().all(|f| self.factors.contains(f)),
                &format!("one of tune.factors per model and point ({cells})"),
            ),
            _ => check(
                "tune.chosen_factors",
                self.chosen_factors.len() as f64,
                self.chosen_factors.is_empty(),
                "empty outside the report stage (spikenav writes it)",
            ),
        }
    }

    /// The index of the factor to choose from the selection's mean trials to criterion per
    /// candidate (in `factors` order): the smallest mean; a tie to the factor nearest 1 (in
    /// log), then the smaller factor.
    pub fn choose(&self, mean_criterion: &[f64]) -> usize {
        assert_eq!(mean_criterion.len(), self.factors.len());
        let key = |k: usize| (mean_criterion[k], self.factors[k].ln().abs(), self.factors[k]);
        (0..self.factors.len())
            .min_by(|&a, &b| key(a).partial_cmp(&key(b)).expect("criterion means are finite"))
            .expect("at least one factor")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tune(factors: &[f64]) -> TuneOptions {
        TuneOptions {
            key: "learning.eta".into(),
            factors: factors.to_vec(),
            selection_seeds: 4,
            selection_first_run_index: 1000,
            stage: None,
            chosen_factors: vec![],
        }
    }

    #[test]
    fn the_fewest_trials_win_and_ties_go_to_the_factor_nearest_one() {
        let t = tune(&[0.25, 0.5, 1.0, 2.0, 4.0]);
        assert_eq!(t.choose(&[12.0, 9.0, 10.0, 11.0, 31.0]), 1);
        assert_eq!(t.choose(&[9.0, 9.0, 9.0, 9.0, 9.0]), 2);
        assert_eq!(t.choose(&[31.0, 9.0, 20.0, 9.0, 31.0]), 1, "0.5 and 2 are as far from 1: the smaller");
    }

    #[test]
    fn bad_sections_are_refused_with_the_field() {
        assert!(tune(&[]).validate(10, 1).unwrap_err().to_string().contains("tune.factors"));
        assert!(tune(&[0.0]).validate(10, 1).unwrap_err().to_string().contains("tune.factors"));
        let mut t = tune(&[1.0]);
        t.selection_first_run_index = 5;
        assert!(t.validate(10, 1).unwrap_err().to_string().contains("selection_first_run_index"));
        let mut t = tune(&[1.0, 2.0]);
        t.stage = Some(Stage::Report);
        t.chosen_factors = vec![3.0];
        assert!(t.validate(10, 1).unwrap_err().to_string().contains("tune.chosen_factors"));
        t.chosen_factors = vec![2.0];
        t.validate(10, 1).unwrap();
    }
}
