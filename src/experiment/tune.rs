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
//! switch_margin_se = 1.0               # keep ×1 unless beaten by more than 1 paired s.e.
//! holdout_seeds = 20                   # optional: every candidate again on held-back seeds
//! holdout_first_run_index = 2000       # held-back replicate r runs as RunId(seed, 2000 + r)
//! ```
//!
//! A tuned experiment runs in two stages, each an ordinary experiment folder (resumable and
//! shard-able like any other, determinism per (seed, run index) as everywhere):
//! - `DIR/selection`: every model × grid point × candidate × selection replicate, on run
//!   indices from `selection_first_run_index` on (disjoint from the report's 0..seeds);
//! - `DIR/report`: every model × grid point × report replicate with the chosen factor
//!   ([`TuneOptions::choose`]). Choosing and reporting on the same seeds would flatter every
//!   cell;
//! - `DIR/holdout` (only with `holdout_seeds > 0`): every candidate again, on a third set of run
//!   indices that neither chose the value nor produced the report. It is the rule's
//!   out-of-sample check — the chosen candidate against the best one on seeds the choice never
//!   saw — and the replication of each reported cell at its chosen value. Structurally it is a
//!   selection stage (same layout, same summary) with its own seeds and run indices.
//!
//! **The choice.** The candidate with the fewest mean trials to criterion on the selection
//! seeds (not reached counted as trials + 1; a tie goes to the factor nearest 1, then the
//! smaller) — but it replaces the model's own value (factor 1) only when it beats it by more
//! than `switch_margin_se` standard errors of the paired difference (the same selection seeds
//! run every candidate, so candidate − ×1 is paired seed by seed). Why: with a few selection
//! seeds the fewest mean often wins by luck. Measured on the shipped experiments with 2
//! selection seeds and the plain fewest-mean rule, the chosen η was slower than the model's
//! own on the report seeds, paired interval clear of zero, in 3 of 15 cells compared; the
//! margin makes a switch need a consistent gain across the selection seeds. With one
//! selection seed (no standard error) or `switch_margin_se = 0` the fewest mean wins. With 8
//! selection seeds the held-back check found the margin costing more than it saves (a slower
//! choice than the held-back best in 20 of 132 cells at one s.e., 11 with none), so the
//! shipped experiments set it to 0 (docs/experiments.md, "How well the rule chooses"). The
//! margin reads the selection's runs and is not part of them: it is left out of a run's
//! experiment digest, and a finished selection is read again with another margin on
//! `--resume` (`super::folder`).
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
/// Folder of the held-back check inside a tuned experiment's output folder.
pub const HOLDOUT_DIR: &str = "holdout";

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
    /// A candidate replaces factor 1 only when its paired mean difference from factor 1 on the
    /// selection seeds is below −`switch_margin_se` × its standard error (0: the fewest mean
    /// wins). Ignored when `factors` has no 1.
    #[serde(default = "default_switch_margin_se")]
    pub switch_margin_se: f64,
    /// Replicates per candidate of the held-back check (`DIR/holdout`); 0: none. Left out of the
    /// stored text when 0, so experiments without it keep their digests.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub holdout_seeds: usize,
    /// Run index of held-back replicate 0; its range must miss the report's and the
    /// selection's run indices.
    #[serde(default = "default_holdout_first_run_index", skip_serializing_if = "is_default_holdout_index")]
    pub holdout_first_run_index: u64,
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

/// Default [`TuneOptions::holdout_first_run_index`].
pub const DEFAULT_HOLDOUT_FIRST_RUN_INDEX: u64 = 2000;

fn default_holdout_first_run_index() -> u64 {
    DEFAULT_HOLDOUT_FIRST_RUN_INDEX
}

fn is_default_holdout_index(i: &u64) -> bool {
    *i == DEFAULT_HOLDOUT_FIRST_RUN_INDEX
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Default [`TuneOptions::switch_margin_se`]: one standard error.
pub const DEFAULT_SWITCH_MARGIN_SE: f64 = 1.0;

fn default_switch_margin_se() -> f64 {
    DEFAULT_SWITCH_MARGIN_SE
}

impl TuneOptions {
    /// Range checks; `seeds` is the report's number of replicates, `cells` models × points.
    pub fn validate(&self, seeds: usize, cells: usize) -> Result<(), ConfigError> {
        check("tune.factors", self.factors.len() as f64, !self.factors.is_empty(), "a non-empty list")?;
        for &f in &self.factors {
            check("tune.factors", f, f > 0.0 && f.is_finite(), "factors > 0, finite")?;
        }
        check("tune.selection_seeds", self.selection_seeds as f64, self.selection_seeds >= 1, "≥ 1")?;
        let m = self.switch_margin_se;
        check("tune.switch_margin_se", m, m >= 0.0 && m.is_finite(), "≥ 0, finite (standard errors)")?;
        check(
            "tune.selection_first_run_index",
            self.selection_first_run_index as f64,
            self.selection_first_run_index >= seeds as u64,
            &format!("≥ seeds = {seeds} (selection and report replicates on disjoint run indices)"),
        )?;
        if self.holdout_seeds > 0 {
            let (h, hn) = (self.holdout_first_run_index, self.holdout_seeds as u64);
            let (sel, sn) = (self.selection_first_run_index, self.selection_seeds as u64);
            let misses = |a: u64, n: u64| h.saturating_add(hn) <= a || h >= a.saturating_add(n);
            check(
                "tune.holdout_first_run_index",
                h as f64,
                misses(0, seeds as u64) && misses(sel, sn) && h.checked_add(hn).is_some(),
                &format!(
                    "a range of {hn} run indices that misses the report's 0–{} and the selection's {sel}–{} \
                     (held-back seeds are seeds neither stage used)",
                    seeds.saturating_sub(1),
                    sel + sn.saturating_sub(1)
                ),
            )?;
        }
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

    /// The held-back check as a selection stage of its own: every candidate on
    /// `holdout_seeds` replicates from `holdout_first_run_index` on (`None` without one).
    pub fn holdout_as_selection(&self) -> Option<TuneOptions> {
        (self.holdout_seeds > 0).then(|| TuneOptions {
            selection_seeds: self.holdout_seeds,
            selection_first_run_index: self.holdout_first_run_index,
            holdout_seeds: 0,
            holdout_first_run_index: DEFAULT_HOLDOUT_FIRST_RUN_INDEX,
            stage: Some(Stage::Selection),
            chosen_factors: vec![],
            ..self.clone()
        })
    }

    /// The index of the factor to choose from the selection's trials to criterion per
    /// candidate (in `factors` order) and per selection replicate (the same replicates for
    /// every candidate): the smallest mean, a tie to the factor nearest 1 (in log), then the
    /// smaller factor; that candidate replaces factor 1 only when
    /// mean(d) < −`switch_margin_se` · s.e.(d), d = its trials − factor 1's, seed by seed.
    pub fn choose(&self, criterion: &[Vec<f64>]) -> usize {
        assert_eq!(criterion.len(), self.factors.len());
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let key = |k: usize| (mean(&criterion[k]), self.factors[k].ln().abs(), self.factors[k]);
        let best = (0..self.factors.len())
            .min_by(|&a, &b| key(a).partial_cmp(&key(b)).expect("criterion means are finite"))
            .expect("at least one factor");
        let Some(base) = self.factors.iter().position(|&f| f == 1.0) else { return best };
        let n = criterion[best].len();
        if best == base || n < 2 {
            return best;
        }
        assert_eq!(criterion[base].len(), n, "paired selection replicates");
        let d: Vec<f64> = criterion[best].iter().zip(&criterion[base]).map(|(b, a)| b - a).collect();
        let m = mean(&d);
        let se = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64 / n as f64).sqrt();
        if m < -self.switch_margin_se * se {
            best
        } else {
            base
        }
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
            switch_margin_se: 0.0,
            holdout_seeds: 0,
            holdout_first_run_index: DEFAULT_HOLDOUT_FIRST_RUN_INDEX,
            stage: None,
            chosen_factors: vec![],
        }
    }

    /// One selection replicate per candidate, from the means.
    fn one_seed(means: &[f64]) -> Vec<Vec<f64>> {
        means.iter().map(|&m| vec![m]).collect()
    }

    #[test]
    fn the_fewest_trials_win_and_ties_go_to_the_factor_nearest_one() {
        let t = tune(&[0.25, 0.5, 1.0, 2.0, 4.0]);
        assert_eq!(t.choose(&one_seed(&[12.0, 9.0, 10.0, 11.0, 31.0])), 1);
        assert_eq!(t.choose(&one_seed(&[9.0, 9.0, 9.0, 9.0, 9.0])), 2);
        assert_eq!(t.choose(&one_seed(&[31.0, 9.0, 20.0, 9.0, 31.0])), 1, "0.5 and 2 are as far from 1: the smaller");
    }

    #[test]
    fn a_candidate_replaces_factor_one_only_by_more_than_the_margin() {
        let mut t = tune(&[1.0 / 3.0, 1.0, 3.0]);
        // ×1/3 wins on the mean (7 vs 9) by luck: one seed better by 8, one worse by 4.
        let lucky = vec![vec![3.0, 11.0], vec![11.0, 7.0], vec![20.0, 20.0]];
        assert_eq!(t.choose(&lucky), 0, "margin 0: the fewest mean wins");
        t.switch_margin_se = 1.0;
        assert_eq!(t.choose(&lucky), 1, "d = (−8, +4): mean −2, s.e. 6: keep ×1");
        // Better on every seed by about as much: a consistent gain switches.
        let steady = vec![vec![5.0, 6.0, 5.0], vec![9.0, 9.0, 10.0], vec![20.0, 20.0, 20.0]];
        assert_eq!(t.choose(&steady), 0);
        // Without a factor 1 there is nothing to keep: the fewest mean wins.
        let t = TuneOptions { switch_margin_se: 1.0, ..tune(&[0.5, 2.0]) };
        assert_eq!(t.choose(&[vec![3.0, 11.0], vec![11.0, 7.0]]), 0);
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

    #[test]
    fn held_back_seeds_must_miss_the_report_and_the_selection() {
        let mut t = tune(&[1.0, 2.0]); // selection 1000–1003, report 0–9
        t.holdout_seeds = 5;
        for bad in [5, 998, 1003] {
            t.holdout_first_run_index = bad;
            let e = t.validate(10, 1).unwrap_err().to_string();
            assert!(e.contains("tune.holdout_first_run_index") && e.contains(&bad.to_string()), "{bad}: {e}");
        }
        for good in [10, 995, 1004, 2000] {
            t.holdout_first_run_index = good;
            t.validate(10, 1).unwrap();
        }
        let h = t.holdout_as_selection().unwrap();
        assert_eq!((h.selection_seeds, h.selection_first_run_index, h.holdout_seeds), (5, 2000, 0));
        assert_eq!(h.stage, Some(Stage::Selection));
        assert!(tune(&[1.0]).holdout_as_selection().is_none());
    }
}
