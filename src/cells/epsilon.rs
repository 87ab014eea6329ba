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
