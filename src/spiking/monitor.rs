//! Synapse monitors (`[recording.synapses]`, `spikenav run --record-synapses`): the tag c_ij
//! and weight w_ij of chosen PC→AC synapses, and optionally the tag field Σ_i c_ij, sampled at
//! each phase boundary of the recorded trials ([`Boundary`]).
//!
//! The synapse object defers work (tags and weights are brought up to date lazily, per block
//! of place cells), so a stored value is not the true one. The monitors read through the exact
//! read-only views, [`PlasticSynapses::tags_at_into`] and [`PlasticSynapses::weights`], which
//! replay the deferred operations into copies: the samples are the true values at the sample
//! time, and taking them changes nothing in the run (tested: a run with monitors is
//! bit-identical to one without, `tests/synapse_monitor.rs`).
//!
//! "The strongest k" are the k synapses with the largest tag c_ij at the end of the first
//! generalisation phase the monitors record (the place cells at the start of that trial × the
//! action cells of its first bump), ties broken by lower i, then j. They are chosen once, then;
//! the one sample before (that phase's start) is kept whole until the choice.

use super::plasticity::PlasticSynapses;
use crate::config::SynapseMonitorConfig;
use crate::task::record::{Boundary, Recorder, SynapseRecord};

/// A sample taken before the strongest pairs were chosen: the whole matrices.
#[derive(Debug, Clone)]
struct Pending {
    tags: Vec<f64>,
    weights: Vec<f64>,
}

#[derive(Debug, Clone)]
pub struct SynapseMonitor {
    cfg: SynapseMonitorConfig,
    n_pc: usize,
    /// Flat indices i·N_PC + j of the monitored synapses, once chosen.
    chosen: Option<Vec<usize>>,
    pending: Vec<Pending>,
    active: bool,
    trial: u32,
    /// Steps of the run so far: the `/steps` row of the current step.
    step: u64,
    record: SynapseRecord,
    tags: Vec<f64>,
}

impl SynapseMonitor {
    pub fn new(cfg: &SynapseMonitorConfig, n_pc: usize) -> Self {
        let explicit: Vec<usize> = cfg.pairs.iter().map(|&[i, j]| i * n_pc + j).collect();
        let selection = match (cfg.pairs.len(), cfg.strongest) {
            (_, 0) => "pairs given in recording.synapses.pairs".to_string(),
            (0, k) => format!("the {k} largest tags c_ij at the end of the first recorded generalisation phase"),
            (_, k) => format!(
                "pairs given in recording.synapses.pairs, then the {k} largest other tags c_ij at the end of \
                 the first recorded generalisation phase"
            ),
        };
        Self {
            chosen: (cfg.strongest == 0).then_some(explicit),
            cfg: cfg.clone(),
            n_pc,
            pending: Vec::new(),
            active: false,
            trial: 0,
            step: 0,
            record: SynapseRecord {
                selection,
                tag_field: cfg.tag_field.then(Vec::new),
                n_pc,
                ..SynapseRecord::default()
            },
            tags: Vec::new(),
        }
    }

    pub fn begin_trial(&mut self, trial: usize) {
        self.trial = trial as u32;
        self.active = self.cfg.records(trial);
    }

    /// The current step is done (after its dopamine sample).
    pub fn end_step(&mut self) {
        self.step += 1;
    }

    /// Sample the synapses at time `t_ms` (the time the agent's synapses have reached).
    pub fn sample(&mut self, syn: &PlasticSynapses, t_ms: f64, boundary: Boundary) {
        if !self.active {
            return;
        }
        syn.tags_at_into(t_ms, &mut self.tags);
        let weights = syn.weights();
        let r = &mut self.record;
        r.time_ms.push(t_ms);
        r.boundary.push(boundary as u8);
        r.trial.push(self.trial);
        r.step.push(self.step);
        if let Some(field) = &mut r.tag_field {
            let n_pc = self.n_pc;
            let start = field.len();
            field.resize(start + n_pc, 0.0);
            for row in self.tags.chunks_exact(n_pc) {
                for (f, c) in field[start..].iter_mut().zip(row) {
                    *f += c;
                }
            }
        }
        if self.chosen.is_none() && boundary == Boundary::GeneralisationEnd {
            self.choose(&self.tags.clone());
        }
        let r = &mut self.record;
        match &self.chosen {
            Some(idx) => {
                r.tag.extend(idx.iter().map(|&k| self.tags[k]));
                r.weight.extend(idx.iter().map(|&k| weights[k]));
            }
            None => self.pending.push(Pending { tags: self.tags.clone(), weights }),
        }
    }

    /// Choose the explicit pairs and the `strongest` largest other tags; fill in the samples
    /// kept whole until now.
    fn choose(&mut self, tags: &[f64]) {
        let mut idx: Vec<usize> = self.cfg.pairs.iter().map(|&[i, j]| i * self.n_pc + j).collect();
        let mut order: Vec<usize> = (0..tags.len()).filter(|k| !idx.contains(k)).collect();
        order.sort_by(|&a, &b| tags[b].total_cmp(&tags[a]).then(a.cmp(&b)));
        idx.extend(order.into_iter().take(self.cfg.strongest));
        for p in self.pending.drain(..) {
            self.record.tag.extend(idx.iter().map(|&k| p.tags[k]));
            self.record.weight.extend(idx.iter().map(|&k| p.weights[k]));
        }
        self.chosen = Some(idx);
    }

    /// Report what was recorded (the end of the run). Without a recorded generalisation phase
    /// the strongest are chosen from the last sample, if any.
    pub fn finish(&mut self, rec: &mut dyn Recorder) {
        if self.chosen.is_none() {
            let last = self.pending.last().map(|p| p.tags.clone()).unwrap_or_default();
            self.choose(&last);
        }
        let n_pc = self.n_pc as u64;
        let idx = self.chosen.as_ref().expect("chosen above");
        self.record.pairs = idx.iter().map(|&k| [k as u64 / n_pc, k as u64 % n_pc]).collect();
        rec.synapses(&self.record);
    }
}
