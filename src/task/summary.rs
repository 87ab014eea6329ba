//! What a run gave, as the trial loops ([`super::trial`], [`super::driven`]) report it: shared by
//! both loops, so it lives below them and neither imports the other for it.

use super::record::TrialRecord;

/// What a whole run gave, for tables and summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSummary {
    pub trials: Vec<TrialRecord>,
    /// Error (deg) of the final navigation map.
    pub final_map_error_deg: f64,
    /// (trial, map error in deg) for the maps recorded after the trials of `recording.map_trials`.
    pub map_errors_deg: Vec<(usize, f64)>,
    /// Set when the run stopped early because a learned quantity became non-finite.
    pub diverged: Option<Divergence>,
    /// Set when the caller asked the run to stop (the `stop` of [`super::trial::run_trials_until`]): the run
    /// ended before the step of that trial, its final map and weights were not reported.
    pub stopped_in_trial: Option<usize>,
}

/// Where a run diverged and the parameters that usually cause it.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Trial (1-based) and step within it (1-based) where the non-finite value was seen.
    pub trial: usize,
    pub step: usize,
    /// Which quantity, e.g. `δ = NaN`.
    pub what: String,
    /// `key = value` of the parameters that usually make a run diverge.
    pub suspects: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the run diverged: {} at step {} of trial {} (weights, tags, Q or δ became non-finite; the run was \
             stopped there and its file left unfinished). This usually means a learning rate, trace or gain too \
             large for the rewards: {}",
            self.what, self.step, self.trial, self.suspects
        )
    }
}
