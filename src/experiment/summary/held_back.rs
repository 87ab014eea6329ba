//! The held-back check of a tuned experiment (`DIR/holdout`, [`crate::experiment::tune`]):
//! every candidate run again on seeds that neither chose the value nor produced the report.
//! Per cell it says how the chosen candidate does there (the replication of the reported
//! cell at its chosen value) and which candidate is best there (the rule's out-of-sample
//! check), with the paired difference chosen − best over the held-back seeds.

use super::tune_table::per_seed;
use super::{Summary, TuneTable};
use crate::stats::{mean_ci, plural};

/// The held-back check, per cell (cells in plan order: model, then point).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldBack {
    pub factors: Vec<f64>,
    pub seeds: usize,
    pub first_run_index: u64,
    /// Per cell: the candidate the selection chose.
    pub chosen: Vec<usize>,
    /// Per cell: the candidate with the fewest mean trials to criterion on the held-back
    /// seeds (a tie to the factor nearest 1, then the smaller: the selection's order).
    pub best: Vec<usize>,
    /// Per cell, per candidate: mean and 95 % half-width of trials to criterion, runs that
    /// reached it, on the held-back seeds.
    pub mean: Vec<Vec<f64>>,
    pub ci: Vec<Vec<f64>>,
    pub reached: Vec<Vec<usize>>,
    /// Per cell: chosen − best, paired over the held-back seeds: mean and 95 % half-width
    /// (0 and 0 where the chosen is the best).
    pub chosen_minus_best: Vec<(f64, f64)>,
}

impl HeldBack {
    /// From the selection's table and the complete held-back stage's summary; `None` when the
    /// two do not have the same cells and candidates.
    pub fn new(selection: &TuneTable, holdout: &Summary) -> Option<Self> {
        let t = holdout.plan.experiment.file.tune.as_ref()?;
        let seeds = per_seed(holdout);
        if t.factors != selection.factors || seeds.len() != selection.chosen.len() {
            return None;
        }
        // The best on the held-back seeds: the plain fewest mean (no margin: nothing to keep).
        let plain = crate::experiment::tune::TuneOptions { switch_margin_se: 0.0, ..t.clone() };
        let best: Vec<usize> = seeds.iter().map(|c| plain.choose(c)).collect();
        let chosen_minus_best = seeds
            .iter()
            .zip(&selection.chosen)
            .zip(&best)
            .map(|((c, &a), &b)| {
                let d: Vec<f64> = c[a].iter().zip(&c[b]).map(|(x, y)| x - y).collect();
                if a == b {
                    (0.0, 0.0)
                } else {
                    mean_ci(&d)
                }
            })
            .collect();
        // The candidates' statistics on the held-back seeds, as the selection table has them.
        let held = TuneTable::from_selection(holdout);
        Some(Self {
            factors: t.factors.clone(),
            seeds: t.selection_seeds,
            first_run_index: t.selection_first_run_index,
            chosen: selection.chosen.clone(),
            best,
            mean: held.mean,
            ci: held.ci,
            reached: held.reached,
            chosen_minus_best,
        })
    }

    /// Cells where the chosen candidate is slower than the best one on the held-back seeds
    /// with the paired interval clear of zero.
    pub fn worse_cells(&self) -> usize {
        self.chosen_minus_best.iter().filter(|(m, ci)| m - ci > 0.0).count()
    }

    /// The printed check: one line per cell.
    pub fn text(&self, labels: &[String]) -> String {
        let mut s = format!(
            "held-back check ({} per candidate, run indices from {}; mean trials to criterion ± 95 % (reached)): \
             the chosen candidate against the best one on seeds the choice never saw; {} of {} slower, interval clear of 0\n",
            plural(self.seeds, "seed"),
            self.first_run_index,
            self.worse_cells(),
            self.chosen.len()
        );
        s.push_str(&format!("{:<44} {:>22} {:>22} {:>22}\n", "cell", "chosen", "best held-back", "chosen − best"));
        for (c, label) in labels.iter().enumerate() {
            let cell = |k: usize| {
                format!(
                    "×{} {:.1} ± {:.1} ({}/{})",
                    self.factors[k], self.mean[c][k], self.ci[c][k], self.reached[c][k], self.seeds
                )
            };
            let (m, ci) = self.chosen_minus_best[c];
            let diff =
                if self.chosen[c] == self.best[c] { "(same)".to_string() } else { format!("{m:+.1} ± {ci:.1}") };
            s.push_str(&format!("{label:<44} {:>22} {:>22} {diff:>22}\n", cell(self.chosen[c]), cell(self.best[c])));
        }
        s
    }
}
