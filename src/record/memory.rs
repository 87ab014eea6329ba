//! An in-memory recorder: what tests, validation and experiment summaries read back.

use super::{Population, Recorder, StepRecord, SynapseRecord, TrialRecord};
use crate::task::NavigationMap;
use std::collections::BTreeMap;

#[derive(Debug, Default, Clone)]
pub struct MemoryRecorder {
    pub steps: Vec<StepRecord>,
    pub trials: Vec<TrialRecord>,
    pub step_values: BTreeMap<String, Vec<f64>>,
    /// Spikes per population as (time ms, node id); kept only when `keep_spikes` is set.
    pub spikes: BTreeMap<&'static str, Vec<(f64, u64)>>,
    pub spike_counts: BTreeMap<&'static str, u64>,
    pub keep_spikes: bool,
    /// Maps keyed by (prefix, trial).
    pub maps: BTreeMap<(String, Option<usize>), NavigationMap>,
    pub matrices: BTreeMap<String, (usize, usize, Vec<f64>)>,
    pub attributes: BTreeMap<String, f64>,
    pub synapses: Option<SynapseRecord>,
}

impl MemoryRecorder {
    pub fn new() -> Self {
        Self::default()
    }

    /// A recorder that also keeps every spike.
    pub fn keeping_spikes() -> Self {
        Self { keep_spikes: true, ..Self::default() }
    }

    /// Latency per trial.
    pub fn latencies(&self) -> Vec<f64> {
        self.trials.iter().map(|t| t.latency as f64).collect()
    }
}

impl Recorder for MemoryRecorder {
    fn step(&mut self, step: &StepRecord) {
        self.steps.push(*step);
    }
    fn trial(&mut self, trial: &TrialRecord) {
        self.trials.push(*trial);
    }
    fn step_value(&mut self, path: &str, value: f64) {
        self.step_values.entry(path.to_string()).or_default().push(value);
    }
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]) {
        *self.spike_counts.entry(population.name()).or_default() += times_ms.len() as u64;
        if self.keep_spikes {
            let v = self.spikes.entry(population.name()).or_default();
            v.extend(times_ms.iter().copied().zip(node_ids.iter().copied()));
        }
    }
    fn navigation_map(&mut self, prefix: &str, trial: Option<usize>, map: &NavigationMap) {
        self.maps.insert((prefix.to_string(), trial), map.clone());
    }
    fn matrix(&mut self, path: &str, rows: usize, cols: usize, data: &[f64]) {
        self.matrices.insert(path.to_string(), (rows, cols, data.to_vec()));
    }
    fn attribute(&mut self, name: &str, value: f64) {
        self.attributes.insert(name.to_string(), value);
    }
    fn synapses(&mut self, record: &SynapseRecord) {
        self.synapses = Some(record.clone());
    }
}

/// Forward everything to two recorders (e.g. the run file and an in-memory summary).
pub struct Tee<'a> {
    pub a: &'a mut dyn Recorder,
    pub b: &'a mut dyn Recorder,
}

impl Recorder for Tee<'_> {
    fn step(&mut self, s: &StepRecord) {
        self.a.step(s);
        self.b.step(s);
    }
    fn trial(&mut self, t: &TrialRecord) {
        self.a.trial(t);
        self.b.trial(t);
    }
    fn step_value(&mut self, p: &str, v: f64) {
        self.a.step_value(p, v);
        self.b.step_value(p, v);
    }
    fn spikes(&mut self, pop: Population, t: &[f64], ids: &[u64]) {
        self.a.spikes(pop, t, ids);
        self.b.spikes(pop, t, ids);
    }
    fn navigation_map(&mut self, prefix: &str, trial: Option<usize>, m: &NavigationMap) {
        self.a.navigation_map(prefix, trial, m);
        self.b.navigation_map(prefix, trial, m);
    }
    fn matrix(&mut self, p: &str, r: usize, c: usize, d: &[f64]) {
        self.a.matrix(p, r, c, d);
        self.b.matrix(p, r, c, d);
    }
    fn attribute(&mut self, n: &str, v: f64) {
        self.a.attribute(n, v);
        self.b.attribute(n, v);
    }
    fn synapses(&mut self, r: &SynapseRecord) {
        self.a.synapses(r);
        self.b.synapses(r);
    }
}
