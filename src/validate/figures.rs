//! Validation figures with their tolerances, the printed table, and trials to criterion.

use crate::task::TrialSummary;

/// How a figure is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    AtLeast(f64),
    AtMost(f64),
    Within(f64, f64),
    /// Reported, not judged.
    None,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Attribute name under `/validation`.
    pub key: String,
    pub label: String,
    pub value: f64,
    pub tolerance: Tolerance,
}

impl Figure {
    pub fn at_least(key: &str, label: &str, value: f64, min: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::AtLeast(min) }
    }
    pub fn at_most(key: &str, label: &str, value: f64, max: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::AtMost(max) }
    }
    pub fn within(key: &str, label: &str, value: f64, lo: f64, hi: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::Within(lo, hi) }
    }
    pub fn report(key: &str, label: &str, value: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::None }
    }

    /// Within tolerance (a NaN never is).
    pub fn passes(&self) -> bool {
        let v = self.value;
        match self.tolerance {
            Tolerance::AtLeast(m) => v >= m,
            Tolerance::AtMost(m) => v <= m,
            Tolerance::Within(lo, hi) => (lo..=hi).contains(&v),
            Tolerance::None => true,
        }
    }

    fn tolerance_text(&self) -> String {
        match self.tolerance {
            Tolerance::AtLeast(m) => format!("≥ {m}"),
            Tolerance::AtMost(m) => format!("≤ {m}"),
            Tolerance::Within(lo, hi) => format!("in [{lo}, {hi}]"),
            Tolerance::None => "(reported)".into(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ValidationReport {
    pub figures: Vec<Figure>,
}

impl ValidationReport {
    pub fn new(figures: Vec<Figure>) -> Self {
        Self { figures }
    }

    pub fn all_pass(&self) -> bool {
        self.figures.iter().all(Figure::passes)
    }

    pub fn get(&self, key: &str) -> Option<&Figure> {
        self.figures.iter().find(|f| f.key == key)
    }

    /// The table `spikenav validate` prints.
    pub fn table(&self) -> String {
        let mut s = format!("{:<44} {:>10}  {:<14} {}\n", "figure", "value", "tolerance", "");
        for f in &self.figures {
            let mark = match (f.tolerance, f.passes()) {
                (Tolerance::None, _) => "",
                (_, true) => "pass",
                (_, false) => "FAIL",
            };
            s.push_str(&format!("{:<44} {:>10.3}  {:<14} {}\n", f.label, f.value, f.tolerance_text(), mark));
        }
        s
    }
}

/// Latency ratio (mean latency / mean optimal latency over runs) of trial k, smoothed over a
/// trailing window of this many trials, that defines the criterion.
pub const CRITERION_WINDOW: usize = 5;
/// The criterion: latency at most this multiple of the optimal straight-line latency.
pub const CRITERION_RATIO: f64 = 2.0;

/// Trials to criterion of a set of runs: the first trial k (1-based) from which the mean
/// latency over runs, averaged over a trailing window of [`CRITERION_WINDOW`] trials, stays at
/// or below [`CRITERION_RATIO`] × the mean optimal latency until the last trial. NaN if never.
pub fn trials_to_criterion(runs: &[TrialSummary]) -> f64 {
    let n = runs.iter().map(|r| r.trials.len()).min().unwrap_or(0);
    if n == 0 {
        return f64::NAN;
    }
    let mean_at = |k: usize, f: &dyn Fn(&crate::record::TrialRecord) -> f64| -> f64 {
        runs.iter().map(|r| f(&r.trials[k])).sum::<f64>() / runs.len() as f64
    };
    let ok: Vec<bool> = (0..n)
        .map(|k| {
            let lo = (k + 1).saturating_sub(CRITERION_WINDOW);
            let lat: f64 = (lo..=k).map(|j| mean_at(j, &|t| t.latency as f64)).sum();
            let opt: f64 = (lo..=k).map(|j| mean_at(j, &|t| t.optimal_latency as f64)).sum();
            lat <= CRITERION_RATIO * opt
        })
        .collect();
    match (0..n).rev().take_while(|&k| ok[k]).last() {
        Some(k) => (k + 1) as f64,
        None => f64::NAN,
    }
}

/// How the criterion is defined, in words (stored with the figures).
pub fn trials_to_criterion_text() -> String {
    format!(
        "first trial from which the {CRITERION_WINDOW}-trial trailing mean latency (over seeds) stays ≤ {CRITERION_RATIO} × the mean optimal latency"
    )
}
