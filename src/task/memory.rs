//! An in-memory recorder: what tests, validation and the run file keep of a run (everything
//! but spikes, which the run file streams to disk). The run file
//! (`record::RunFile`) buffers its tables in one and writes them when it is finished;
//! `record::RunFileReader` reads a finished file back into one. A recorder that keeps its
//! tables in one and takes only the spikes itself implements [`TablesInMemory`].

use super::record::WeightsView;
use super::record::{
    CalibrationRecord, DrivenStepRecord, DrivenTrialRecord, Population, Recorder, ShadowFinalRecord, ShadowStepRecord,
    SpikingRunRecord, SpikingStepRecord, StepRecord, SynapseRecord, TrialRecord,
};
use super::NavigationMap;
use std::collections::BTreeMap;

/// A dense row-major matrix owned by a recorder.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl From<&WeightsView<'_>> for Matrix {
    fn from(w: &WeightsView<'_>) -> Self {
        Self { rows: w.n_ac, cols: w.n_pc, data: w.data.to_vec() }
    }
}

/// The shadow rate model's final weights and map, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowFinal {
    pub weights: Matrix,
    pub map: NavigationMap,
}

#[derive(Debug, Default, Clone, PartialEq)]
pub struct MemoryRecorder {
    pub steps: Vec<StepRecord>,
    pub trials: Vec<TrialRecord>,
    pub spiking_steps: Vec<SpikingStepRecord>,
    pub shadow_steps: Vec<ShadowStepRecord>,
    pub driven_trials: Vec<DrivenTrialRecord>,
    pub driven_steps: Vec<DrivenStepRecord>,
    pub spiking_run: Option<SpikingRunRecord>,
    pub calibration: Option<CalibrationRecord>,
    /// The agent's navigation maps: after trial K (`Some(K)`) and the final one (`None`).
    pub maps: BTreeMap<Option<usize>, NavigationMap>,
    pub final_weights: Option<Matrix>,
    pub shadow_final: Option<ShadowFinal>,
    pub synapses: Option<SynapseRecord>,
}

impl MemoryRecorder {
    pub fn new() -> Self {
        Self::default()
    }

    /// The final navigation map, once the run is over.
    pub fn final_map(&self) -> Option<&NavigationMap> {
        self.maps.get(&None)
    }
}

impl Recorder for MemoryRecorder {
    fn step(&mut self, step: &StepRecord) {
        self.steps.push(*step);
    }
    fn trial(&mut self, trial: &TrialRecord) {
        self.trials.push(*trial);
    }
    fn spiking_step(&mut self, step: &SpikingStepRecord) {
        self.spiking_steps.push(*step);
    }
    fn shadow_step(&mut self, step: &ShadowStepRecord) {
        self.shadow_steps.push(*step);
    }
    fn driven_trial(&mut self, trial: &DrivenTrialRecord) {
        self.driven_trials.push(*trial);
    }
    fn driven_step(&mut self, step: &DrivenStepRecord) {
        self.driven_steps.push(*step);
    }
    fn spiking_run(&mut self, run: &SpikingRunRecord) {
        self.spiking_run = Some(*run);
    }
    fn calibration(&mut self, record: &CalibrationRecord) {
        self.calibration = Some(record.clone());
    }
    fn navigation_map(&mut self, trial: Option<usize>, map: &NavigationMap) {
        self.maps.insert(trial, map.clone());
    }
    fn final_weights(&mut self, weights: &WeightsView) {
        self.final_weights = Some(weights.into());
    }
    fn shadow_final(&mut self, record: &ShadowFinalRecord) {
        self.shadow_final = Some(ShadowFinal { weights: (&record.weights).into(), map: record.map.clone() });
    }
    fn synapses(&mut self, record: &SynapseRecord) {
        self.synapses = Some(record.clone());
    }
}

/// A recorder that keeps every record but the spikes in a [`MemoryRecorder`] and takes the
/// spikes itself: the run file (`record::RunFile`, which streams them to disk) and the API's
/// in-memory run (`api::run`, which keeps them when asked). [`Recorder`] comes with it.
pub trait TablesInMemory {
    /// Where the records other than spikes go.
    fn tables(&mut self) -> &mut MemoryRecorder;
    /// A batch of spikes ([`Recorder::spikes`]).
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]);
}

impl<T: TablesInMemory> Recorder for T {
    fn step(&mut self, step: &StepRecord) {
        self.tables().step(step);
    }
    fn trial(&mut self, trial: &TrialRecord) {
        self.tables().trial(trial);
    }
    fn spiking_step(&mut self, step: &SpikingStepRecord) {
        self.tables().spiking_step(step);
    }
    fn shadow_step(&mut self, step: &ShadowStepRecord) {
        self.tables().shadow_step(step);
    }
    fn driven_trial(&mut self, trial: &DrivenTrialRecord) {
        self.tables().driven_trial(trial);
    }
    fn driven_step(&mut self, step: &DrivenStepRecord) {
        self.tables().driven_step(step);
    }
    fn spiking_run(&mut self, run: &SpikingRunRecord) {
        self.tables().spiking_run(run);
    }
    fn calibration(&mut self, record: &CalibrationRecord) {
        self.tables().calibration(record);
    }
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]) {
        TablesInMemory::spikes(self, population, times_ms, node_ids);
    }
    fn navigation_map(&mut self, trial: Option<usize>, map: &NavigationMap) {
        self.tables().navigation_map(trial, map);
    }
    fn final_weights(&mut self, weights: &WeightsView) {
        self.tables().final_weights(weights);
    }
    fn shadow_final(&mut self, record: &ShadowFinalRecord) {
        self.tables().shadow_final(record);
    }
    fn synapses(&mut self, record: &SynapseRecord) {
        self.tables().synapses(record);
    }
}
