//! Validation figures with their tolerances, the printed table, and trials to criterion.

use crate::task::TrialSummary;

/// How a figure is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    AtLeast(f64),
    AtMost(f64),
    Within(f64, f64),
    /// A goal the model is measured against but not judged by (at most this): the table marks
    /// it "goal not met" when missed, `all_pass` ignores it.
    Goal(f64),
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
    pub fn goal(key: &str, label: &str, value: f64, max: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::Goal(max) }
    }
    pub fn report(key: &str, label: &str, value: f64) -> Self {
        Self { key: key.into(), label: label.into(), value, tolerance: Tolerance::None }
    }

    /// Within tolerance (a NaN never is); a goal or a reported figure always passes.
    pub fn passes(&self) -> bool {
        let v = self.value;
        match self.tolerance {
            Tolerance::AtLeast(m) => v >= m,
            Tolerance::AtMost(m) => v <= m,
            Tolerance::Within(lo, hi) => (lo..=hi).contains(&v),
            Tolerance::Goal(_) | Tolerance::None => true,
        }
    }

    /// A goal that is met (a NaN never is); `None` for a figure that is not a goal.
    pub fn meets_goal(&self) -> Option<bool> {
        match self.tolerance {
            Tolerance::Goal(m) => Some(self.value <= m),
            _ => None,
        }
    }

    fn tolerance_text(&self) -> String {
        // Bounds computed from margins (1 − 0.36) print as 0.64, not 0.6399999999999999.
        let b = |x: f64| {
            let t = format!("{x:.6}");
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        };
        match self.tolerance {
            Tolerance::AtLeast(m) => format!("≥ {}", b(m)),
            Tolerance::AtMost(m) => format!("≤ {}", b(m)),
            Tolerance::Within(lo, hi) => format!("in [{}, {}]", b(lo), b(hi)),
            Tolerance::Goal(m) => format!("goal ≤ {}", b(m)),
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
        let mut s = format!("{:<46} {:>10}  {:<16} {}\n", "figure", "value", "tolerance", "");
        for f in &self.figures {
            let mark = match (f.tolerance, f.passes(), f.meets_goal()) {
                (Tolerance::None, _, _) => "",
                (_, _, Some(true)) => "goal met",
                (_, _, Some(false)) => "goal NOT met",
                (_, true, _) => "pass",
                (_, false, _) => "FAIL",
            };
            s.push_str(&format!("{:<46} {:>10.3}  {:<16} {}\n", f.label, f.value, f.tolerance_text(), mark));
        }
        s
    }
}

/// Window (trials) and factor of the criterion; the same as an experiment's defaults.
pub const CRITERION_WINDOW: usize = 5;
pub const CRITERION_RATIO: f64 = 2.0;

/// Mean trials to criterion over runs (per run as [`crate::stats::trials_to_criterion`]
/// defines it; a run that never reaches it counts as trials + 1, as experiment summaries do).
pub fn trials_to_criterion(runs: &[TrialSummary]) -> f64 {
    crate::stats::mean(&trials_to_criterion_per_run(runs))
}

/// Trials to criterion of each run (never: trials + 1).
pub fn trials_to_criterion_per_run(runs: &[TrialSummary]) -> Vec<f64> {
    runs.iter()
        .map(|r| {
            let lat: Vec<f64> = r.trials.iter().map(|t| t.latency as f64).collect();
            let opt: Vec<f64> = r.trials.iter().map(|t| t.optimal_latency as f64).collect();
            let reached = crate::stats::trials_to_criterion(&lat, &opt, CRITERION_WINDOW, CRITERION_RATIO);
            crate::stats::criterion_value(reached, lat.len())
        })
        .collect()
}

/// How the criterion is defined, in words (stored with the figures).
pub fn trials_to_criterion_text() -> String {
    format!(
        "mean over seeds of the first trial k from which every {CRITERION_WINDOW}-trial window has mean latency ≤ {CRITERION_RATIO} × its mean optimal latency (never: trials + 1)"
    )
}
