//! Short readable tables for the terminal.

use crate::task::record::TrialRecord;

/// Trial blocks (1-based, inclusive) for a run of `n` trials: 1, 2–3, 4–10, then tens.
pub fn trial_blocks(n: usize) -> Vec<(usize, usize)> {
    let mut blocks = vec![];
    let mut edges = vec![1, 3, 10];
    let mut e = 20;
    while e < n {
        edges.push(e);
        e += 10;
    }
    edges.push(n);
    let mut lo = 1;
    for &hi in &edges {
        let hi = hi.min(n);
        if hi >= lo {
            blocks.push((lo, hi));
            lo = hi + 1;
        }
    }
    blocks
}

/// Latency per trial block: mean latency, mean optimal latency, their ratio, censored trials.
pub fn latency_table(trials: &[TrialRecord]) -> String {
    let mut s = String::from("trials     latency   optimal   ratio   censored\n           (steps)   (steps)\n");
    for (lo, hi) in trial_blocks(trials.len()) {
        let b = &trials[lo - 1..hi];
        let n = b.len() as f64;
        let lat = b.iter().map(|t| t.latency as f64).sum::<f64>() / n;
        let opt = b.iter().map(|t| t.optimal_latency as f64).sum::<f64>() / n;
        let cens = b.iter().filter(|t| t.censored).count();
        let label = if lo == hi { format!("{lo}") } else { format!("{lo}-{hi}") };
        s.push_str(&format!("{label:<9} {lat:>8.1} {opt:>9.1} {:>7.2} {cens:>10}\n", lat / opt));
    }
    s
}

pub use crate::stats::plural;

#[cfg(test)]
mod tests {
    use super::plural;

    #[test]
    fn plural_only_after_counts_other_than_one() {
        assert_eq!(plural(1, "run"), "1 run");
        assert_eq!(plural(0, "map"), "0 maps");
        assert_eq!(plural(12, "trial"), "12 trials");
    }
}
