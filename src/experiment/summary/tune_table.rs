//! The selection table of a tuned experiment ([`super::super::tune`]): per report cell, the
//! candidates' trials to criterion and which one was chosen, and its printed form.

use super::{GroupStats, Summary};
use crate::stats::criterion_value;

/// The selection table of a tuned experiment, per report group (= cell) and candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneTable {
    pub key: String,
    pub factors: Vec<f64>,
    pub selection_seeds: usize,
    pub selection_first_run_index: u64,
    /// [`crate::experiment::tune::TuneOptions::switch_margin_se`].
    pub switch_margin_se: f64,
    /// Per cell, per candidate: the value of the key, mean and CI of trials to criterion,
    /// runs that reached it.
    pub value: Vec<Vec<f64>>,
    pub mean: Vec<Vec<f64>>,
    pub ci: Vec<Vec<f64>>,
    pub reached: Vec<Vec<usize>>,
    /// Per cell, per candidate: selection runs that diverged (counted as not reached).
    pub diverged: Vec<Vec<usize>>,
    /// Per cell: the chosen candidate.
    pub chosen: Vec<usize>,
}

/// Per cell, per candidate: trials to criterion per replicate of a complete selection-stage
/// summary (groups in plan order: cell, then candidate; plan order within a group is replicate
/// order, the same replicates for every candidate); not reached counts as trials + 1.
pub(super) fn per_seed(sel: &Summary) -> Vec<Vec<Vec<f64>>> {
    let k = sel.plan.experiment.file.tune.as_ref().expect("a tuned experiment").factors.len();
    let n_trials = sel.plan.experiment.file.trials;
    sel.groups
        .chunks(k)
        .map(|c| {
            c.iter().map(|g| g.runs.iter().map(|&i| criterion_value(sel.criterion[i], n_trials)).collect()).collect()
        })
        .collect()
}

impl TuneTable {
    /// The table of a complete selection stage (groups in plan order: cell, then candidate).
    pub fn from_selection(sel: &Summary) -> Self {
        let t = sel.plan.experiment.file.tune.as_ref().expect("a tuned experiment");
        let k = t.factors.len();
        let cells: Vec<&[GroupStats]> = sel.groups.chunks(k).collect();
        let per = |f: &dyn Fn(&GroupStats) -> f64| -> Vec<Vec<f64>> {
            cells.iter().map(|c| c.iter().map(f).collect()).collect()
        };
        let mean = per(&|g| g.criterion_mean);
        let per_seed = per_seed(sel);
        TuneTable {
            key: t.key.clone(),
            factors: t.factors.clone(),
            selection_seeds: t.selection_seeds,
            selection_first_run_index: t.selection_first_run_index,
            switch_margin_se: t.switch_margin_se,
            value: per(&|g| sel.tuned_value(g).unwrap_or(f64::NAN)),
            ci: per(&|g| g.criterion_ci),
            reached: cells.iter().map(|c| c.iter().map(|g| g.criterion_reached).collect()).collect(),
            diverged: cells.iter().map(|c| c.iter().map(|g| g.diverged).collect()).collect(),
            chosen: per_seed.iter().map(|c| t.choose(c)).collect(),
            mean,
        }
    }

    /// The chosen factor per cell (the report stage's `tune.chosen_factors`).
    pub fn chosen_factors(&self) -> Vec<f64> {
        self.chosen.iter().map(|&k| self.factors[k]).collect()
    }

    /// The printed selection table: one line per cell, mean trials to criterion (reached) per
    /// candidate, the chosen one marked `*`.
    pub fn text(&self, labels: &[String]) -> String {
        let mut s = format!(
            "selection of {} ({} seeds per candidate, run indices from {}; mean trials to criterion (reached), * = chosen: \
             the fewest, if it beats ×1 by more than {} paired s.e.; d = runs that diverged ({} in all), counted as not \
             reached):\n",
            self.key,
            self.selection_seeds,
            self.selection_first_run_index,
            self.switch_margin_se,
            self.diverged.iter().flatten().sum::<usize>()
        );
        s.push_str(&format!("{:<44}", "cell"));
        for f in &self.factors {
            s.push_str(&format!(" {:>16}", format!("×{f}")));
        }
        s.push('\n');
        for (c, label) in labels.iter().enumerate() {
            s.push_str(&format!("{label:<44}"));
            for k in 0..self.factors.len() {
                let mark = if self.chosen[c] == k { "*" } else { " " };
                let div = match self.diverged[c][k] {
                    0 => String::new(),
                    d => format!(" {d}d"),
                };
                let cell =
                    format!("{:.1} ({}/{}{div}){mark}", self.mean[c][k], self.reached[c][k], self.selection_seeds);
                s.push_str(&format!(" {cell:>16}"));
            }
            s.push('\n');
        }
        s
    }
}
