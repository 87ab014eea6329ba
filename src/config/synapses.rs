//! `[recording.synapses]`: synapse monitors of a spiking run (the eligibility trace of chosen
//! PC→AC synapses through a trial). Absent = no monitors; the trajectory is the same either
//! way (the monitors only read, see `spiking::monitor`).

use super::error::check;
use super::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynapseMonitorConfig {
    /// (action cell i, place cell j) pairs, 0-based: the synapse j → i.
    #[serde(default)]
    pub pairs: Vec<[usize; 2]>,
    /// Also monitor the k synapses with the largest tag c_ij at the end of the first
    /// generalisation phase the monitors record (chosen once; ties by lower i, then j).
    #[serde(default)]
    pub strongest: usize,
    /// Also record the tag field Σ_i c_ij of every place cell j (the replay's heat map).
    #[serde(default)]
    pub tag_field: bool,
    /// Trials (1-based) whose phase boundaries are recorded; empty = every trial.
    #[serde(default)]
    pub trials: Vec<usize>,
}

impl SynapseMonitorConfig {
    /// Whether the monitors record trial `trial` (1-based).
    pub fn records(&self, trial: usize) -> bool {
        self.trials.is_empty() || self.trials.contains(&trial)
    }

    /// Pairs inside the network, something to record, trials counted from 1.
    pub fn validate(&self, n_ac: usize, n_pc: usize) -> Result<(), ConfigError> {
        for &[i, j] in &self.pairs {
            let allowed = format!("action cell < n_ac = {n_ac}");
            check("recording.synapses.pairs (action cell)", i as f64, i < n_ac, &allowed)?;
            let allowed = format!("place cell < N_PC = {n_pc}");
            check("recording.synapses.pairs (place cell)", j as f64, j < n_pc, &allowed)?;
        }
        let all = n_ac * n_pc;
        check(
            "recording.synapses.strongest",
            self.strongest as f64,
            self.strongest <= all,
            &format!("≤ N_AC·N_PC = {all}"),
        )?;
        let any = !self.pairs.is_empty() || self.strongest > 0 || self.tag_field;
        check(
            "recording.synapses.strongest",
            self.strongest as f64,
            any,
            "≥ 1, or some pairs, or tag_field = true (a monitor must record something)",
        )?;
        for &k in &self.trials {
            check("recording.synapses.trials", k as f64, k >= 1, "≥ 1 (trials count from 1)")?;
        }
        Ok(())
    }
}
