//! The summary's measures of a model that moves itself on its own task (Brzosko et al. 2017,
//! docs/brzosko2017.md), where the 2003 model's trials-to-criterion and map errors do not
//! apply (no optimal latency, no navigation map). Per trial block, the mean over runs of each
//! run's block mean, with its 95 % interval (the paper's Fig. 4 measures, as
//! analysis/brzosko2017.py draws them per trial):
//! - `success`: the fraction of trials that reached the goal in force;
//! - `discovered`: whether the goal in force had been found by the trial (cumulative first
//!   discovery, counted afresh from the trial each goal of the schedule starts);
//! - `time_to_goal_s`: the time to the goal over the trials that reached it (a run with none in
//!   the block is left out);
//! - `old_goal`: the fraction of trials with a previous goal that entered it (NaN in blocks
//!   before the goal first moves).

use crate::stats::{mean_ci, mean_pm};
use crate::task::record::DrivenTrialRecord;

/// What the summary keeps of one run's driven trial records, one value per trial.
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenRun {
    /// ms; NaN: the goal was not reached.
    pub time_to_goal_ms: Vec<f64>,
    /// ms; NaN: no visit to the previous goal, or no previous goal.
    pub old_goal_first_ms: Vec<f64>,
    /// Index (0-based) of the goal in force.
    pub goal_index: Vec<f64>,
}

impl DrivenRun {
    pub fn new(records: &[DrivenTrialRecord]) -> Self {
        Self {
            time_to_goal_ms: records.iter().map(|r| r.time_to_goal_ms).collect(),
            old_goal_first_ms: records.iter().map(|r| r.old_goal_first_ms).collect(),
            goal_index: records.iter().map(|r| r.goal_index).collect(),
        }
    }

    /// Per trial: 1 if the goal was reached, else 0.
    fn success(&self) -> Vec<f64> {
        self.time_to_goal_ms.iter().map(|t| f64::from(u8::from(!t.is_nan()))).collect()
    }

    /// Per trial: 1 once the goal in force has been reached in this or an earlier trial of the
    /// same goal, else 0.
    fn discovered(&self) -> Vec<f64> {
        let mut found = false;
        let mut goal = f64::NAN;
        self.time_to_goal_ms
            .iter()
            .zip(&self.goal_index)
            .map(|(t, &g)| {
                if g != goal {
                    (goal, found) = (g, false);
                }
                found |= !t.is_nan();
                f64::from(u8::from(found))
            })
            .collect()
    }

    /// Per trial: seconds to the goal, NaN when not reached.
    fn time_to_goal_s(&self) -> Vec<f64> {
        self.time_to_goal_ms.iter().map(|t| t / 1000.0).collect()
    }

    /// Per trial with a previous goal: 1 if it was entered, else 0; NaN without a previous goal.
    fn old_goal(&self) -> Vec<f64> {
        self.old_goal_first_ms
            .iter()
            .zip(&self.goal_index)
            .map(|(o, &g)| if g > 0.0 { f64::from(u8::from(!o.is_nan())) } else { f64::NAN })
            .collect()
    }
}

/// The four measures, in the order of the table and of [`MEASURES`].
pub const MEASURES: [(&str, &str); 4] = [
    ("success_fraction", "fraction of trials reaching the goal in force"),
    (
        "discovered_fraction",
        "fraction of trials by which the goal in force had been found (cumulative first discovery)",
    ),
    ("time_to_goal_s", "time to the goal (s) over the trials that reached it"),
    ("old_goal_fraction", "fraction of trials with a previous goal that entered it"),
];

/// Per (model, point): for each measure of [`MEASURES`], mean and 95 % half-width per block
/// and the number of runs that had a value.
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenGroup {
    pub mean: [Vec<f64>; 4],
    pub ci: [Vec<f64>; 4],
    pub n: [Vec<usize>; 4],
}

impl DrivenGroup {
    pub fn new(runs: &[&DrivenRun], blocks: &[[usize; 2]]) -> Self {
        let per_trial: Vec<[Vec<f64>; 4]> =
            runs.iter().map(|r| [r.success(), r.discovered(), r.time_to_goal_s(), r.old_goal()]).collect();
        let mut g = DrivenGroup { mean: Default::default(), ci: Default::default(), n: Default::default() };
        for k in 0..MEASURES.len() {
            for b in blocks {
                let xs: Vec<f64> = per_trial.iter().filter_map(|m| block_mean(&m[k][b[0] - 1..b[1]])).collect();
                let (m, ci) = mean_ci(&xs);
                g.mean[k].push(m);
                g.ci[k].push(ci);
                g.n[k].push(xs.len());
            }
        }
        g
    }

    /// The table cells of one measure: "mean ± ci" per block, "-" where no run had a value.
    pub fn cells(&self, k: usize, decimals: usize) -> Vec<String> {
        (0..self.mean[k].len())
            .map(|b| {
                if self.n[k][b] == 0 {
                    "-".into()
                } else {
                    mean_pm(self.mean[k][b], self.ci[k][b], self.n[k][b], decimals)
                }
            })
            .collect()
    }
}

/// Mean of the non-NaN values, `None` when there are none.
fn block_mean(xs: &[f64]) -> Option<f64> {
    let v: Vec<f64> = xs.iter().copied().filter(|x| !x.is_nan()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(times: &[f64], old: &[f64], goals: &[f64]) -> DrivenRun {
        DrivenRun { time_to_goal_ms: times.to_vec(), old_goal_first_ms: old.to_vec(), goal_index: goals.to_vec() }
    }

    #[test]
    fn measures_follow_the_goal_schedule() {
        let nan = f64::NAN;
        // Goal 0 in trials 1–3 (found in trial 2), goal 1 in trials 4–6 (found in trial 6);
        // the old goal entered in trials 4 and 5.
        let r = run(
            &[nan, 2000.0, 1000.0, nan, nan, 4000.0],
            &[nan, nan, nan, 300.0, 500.0, nan],
            &[0., 0., 0., 1., 1., 1.],
        );
        assert_eq!(r.success(), vec![0., 1., 1., 0., 0., 1.]);
        assert_eq!(r.discovered(), vec![0., 1., 1., 0., 0., 1.], "discovery counts afresh for the moved goal");
        let old = r.old_goal();
        assert!(old[..3].iter().all(|x| x.is_nan()) && old[3..] == [1., 1., 0.]);
        let g = DrivenGroup::new(&[&r, &r], &[[1, 3], [4, 6]]);
        assert_eq!(g.mean[0], vec![2.0 / 3.0, 1.0 / 3.0]);
        assert_eq!(g.mean[2], vec![1.5, 4.0], "time over the successful trials only");
        assert!(g.mean[3][0].is_nan() && g.n[3][0] == 0 && g.mean[3][1] == 2.0 / 3.0);
        assert_eq!(g.cells(3, 2)[0], "-");
    }
}
