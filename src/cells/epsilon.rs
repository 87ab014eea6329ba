//! The ε-greedy schedule of the paper's section III: within a trial ε starts at ε_0 and grows
//! exponentially with the steps taken, `ε = min(ε_max, ε_0 · exp(k/τ_ε))`; once ε_max has been
//! held for T_explore steps, k resets to 0 and the cycle restarts. Each trial restarts it.

use crate::config::ExplorationConfig;

#[derive(Debug, Clone)]
pub struct EpsilonSchedule {
    cfg: ExplorationConfig,
    k: usize,
    held: usize,
}

impl EpsilonSchedule {
    pub fn new(cfg: &ExplorationConfig) -> Self {
        Self { cfg: cfg.clone(), k: 0, held: 0 }
    }

    /// Restart the cycle (start of a trial).
    pub fn reset(&mut self) {
        self.k = 0;
        self.held = 0;
    }

    /// ε for the current step.
    pub fn epsilon(&self) -> f64 {
        let c = &self.cfg;
        (c.epsilon_0 * (self.k as f64 / c.tau_epsilon_steps).exp()).min(c.epsilon_max)
    }

    /// Advance by one step taken.
    pub fn advance(&mut self) {
        if self.epsilon() >= self.cfg.epsilon_max {
            self.held += 1;
            if self.held >= self.cfg.t_explore_steps {
                self.reset();
                return;
            }
        }
        self.k += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_exponentially_holds_then_restarts() {
        let cfg =
            ExplorationConfig { epsilon_0: 0.05, epsilon_max: 0.9, tau_epsilon_steps: 30.0, t_explore_steps: 100 };
        let mut s = EpsilonSchedule::new(&cfg);
        let mut eps = vec![];
        for _ in 0..400 {
            eps.push(s.epsilon());
            s.advance();
        }
        assert_eq!(eps[0], 0.05);
        assert!((eps[30] - 0.05 * 1f64.exp()).abs() < 1e-12, "one e-fold after τ_ε steps");
        // ε reaches ε_max at k = ceil(τ ln(ε_max/ε_0)) = 87 and is held for T_explore steps.
        let k_max = (30.0 * (0.9f64 / 0.05).ln()).ceil() as usize;
        assert!(eps[k_max - 1] < 0.9 && eps[k_max] == 0.9);
        assert!(eps[k_max..k_max + 100].iter().all(|&e| e == 0.9));
        assert_eq!(eps[k_max + 100], 0.05, "cycle restarts after the hold");
        assert_eq!(eps[2 * (k_max + 100)], 0.05, "and again");
        s.reset();
        assert_eq!(s.epsilon(), 0.05);
    }
}
