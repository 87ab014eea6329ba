//! V1: the tags c against the rate model's trace p along the spiking agent's own trajectories.
//!
//! The spiking agent and its rate twin run in shadow mode ([`ShadowAgent`]): the spiking agent
//! decides (its a^o, its δ̂), the twin sees the same positions, executed actions a^x and
//! rewards, and both learn. Around each generalisation phase V1's [`ShadowObserver`] reads both
//! eligibility traces and measures three things:
//! - the Pearson correlation of the N_AC × N_PC matrices c and p after the phase (as
//!   `/shadow/corr_tag_trace` of a run file), and its **ceiling**: the correlation of c with
//!   the tags c' of a replica (the same network with spikes of its own, driven along the same
//!   moves, [`SpikingAgent::replica`]). Tags are p's shape plus spike noise, and the noise
//!   caps corr(c, p) at √corr(c, c') (two realisations agree only as far as the noise lets
//!   them), so corr(c, p) / √corr(c, c') is the correlation the tags' noise-free part has with
//!   the trace: 1 when c is p's shape, below when the spiking model pairs other things (an
//!   earlier move's tags left standing, a narrower profile), whatever the noise. Fewer spikes
//!   per τ_+ (a short τ_+, low place-cell rates, a short tag) lower corr(c, p) and the ceiling
//!   alike;
//! - the **credit ratio** of the step: the weight change per unit of δ this step's pairing hands
//!   out over its lifetime, spiking over rate. Spiking: `η_s Σ_n ΣΔc(t_n)`, the step's tag
//!   increment Δc (the tags' lifetime sum after the phase minus before it) at every later pulse
//!   t_n = t_end + T_eval + n T of ordinary moves, with that pulse's η_s. Rate: the twin's
//!   pairing ²r_i·r_j of this move (read from the twin: with the exponential trace it is
//!   p − α·p_before, with a rise–decay twin p also moves by older pairings) times its trace's
//!   total weight `η/(1 − α)` (the calibration's total for every kernel). 1 when calibrated by
//!   credit, whatever the kernel's shape: a
//!   rise–decay tag delivers most of its credit moves later, which one step's increment misses;
//!   a kernel whose total is off (η_s from κ at the pulse for rise–decay) moves it;
//! - the **action-cell profile** of the increments summed over the place cells, aligned on a^x
//!   (Σ_j Δc_ij against ²r_i·Σ_j r_j): where the credit goes on the ring and how wide it is.
//!
//! The rate twin is built from its own model (`twin`), normally the spiking model itself, with
//! that model's trace weights as shadow mode gives them (`Calibration::rate_trace`): a mutation
//! of the validation (`super::mutations`) changes the spiking side only.

use super::bump_fit::BumpProfile;
use super::mutations::AgentEdit;
use super::plan::ValidationPlan;
use crate::config::ModelConfig;
use crate::rng::RunId;
use crate::shadow::{ShadowAgent, ShadowObserver, Twins};
use crate::simulation::{run_agent, spiking_agent};
use crate::spiking::SpikingAgent;
use crate::task::{NullRecorder, Outcome};
use anyhow::Result;
use rayon::prelude::*;

/// V1's per-step series and the aligned increment profiles.
#[derive(Debug, Clone, Default)]
pub struct V1Series {
    /// Tag–trace correlation per step (finite ones only), and the step's trial.
    pub corr: Vec<f64>,
    pub trial: Vec<f64>,
    /// The same steps' correlation of the tags with the replica's: the noise ceiling's square.
    pub corr_replica: Vec<f64>,
    /// The correlation of the steps that follow a direct reward (a wall; the goal ends the
    /// trial) within a trial: both traces were cleared by it, so c and p hold this step's
    /// pairing only (tags kept across the reward would show here).
    pub corr_after_direct_reward: Vec<f64>,
    pub corr_replica_after_direct_reward: Vec<f64>,
    /// Credit ratio η_s·ΣΔc / (η·ΣΔp) per step (steps with ΣΔp > 0).
    pub credit_ratio: Vec<f64>,
    /// Offsets (deg) from a^x, and the mean per-step increment summed over place cells per
    /// offset bin: tags (in units of the trace: ×η_s/η) and trace.
    pub offset_deg: Vec<f64>,
    pub profile_tag: Vec<f64>,
    pub profile_trace: Vec<f64>,
    /// Per step: centre of the tag increment's profile (population vector) vs a^x (deg).
    pub centre_err_deg: Vec<f64>,
}

/// V1's measurements around each generalisation phase of a shadow run.
struct Probe {
    /// η_s / η for a pulse at the end of the generalisation phase (delay 0): the increment
    /// profile's scale.
    credit_scale: f64,
    /// η_s(T_eval) (1 − α) / η: the lifetime credit's scale (pulses of ordinary moves).
    lifetime_scale: f64,
    /// T_eval and T_cycle: the first pulse after a phase and the pulses' period.
    t_eval_ms: f64,
    cycle_ms: f64,
    lifetime_before: f64,
    t_gen_ms: f64,
    trial: usize,
    /// The last outcome was a direct reward (this step follows it).
    after_direct_reward: bool,
    tags_before: Vec<f64>,
    /// Per step: corr(c, p), trial, corr(c, c').
    corr: Vec<(f64, f64, f64)>,
    corr_after_direct_reward: Vec<(f64, f64)>,
    ratio: Vec<f64>,
    tag_profile: BumpProfile,
    trace_profile: BumpProfile,
    scratch: Vec<f64>,
}

impl Probe {
    fn new(cfg: &ModelConfig, twin: &ModelConfig, spiking: &crate::spiking::SpikingAgent) -> Self {
        let n_ac = cfg.action_cells.n_ac;
        let (t_eval_ms, cycle_ms) = (cfg.theta.evaluation_ms, cfg.theta.cycle_ms());
        let alpha = twin.learning.alpha(cycle_ms);
        Self {
            credit_scale: spiking.eta_s(0.0) / twin.learning.eta,
            lifetime_scale: spiking.eta_s(t_eval_ms) * (1.0 - alpha) / twin.learning.eta,
            t_eval_ms,
            cycle_ms,
            lifetime_before: 0.0,
            t_gen_ms: cfg.theta.generalisation_ms,
            trial: 0,
            after_direct_reward: false,
            tags_before: Vec::new(),
            corr: Vec::new(),
            corr_after_direct_reward: Vec::new(),
            ratio: Vec::new(),
            tag_profile: BumpProfile::new(n_ac),
            trace_profile: BumpProfile::new(n_ac),
            scratch: Vec::new(),
        }
    }

    /// Sum of each row (action cell) of a row-major N_AC × N_PC matrix, into `out`.
    fn row_sums(m: &[f64], n_ac: usize, out: &mut Vec<f64>) {
        let n_pc = m.len() / n_ac;
        out.clear();
        out.extend(m.chunks(n_pc).map(|row| row.iter().sum::<f64>()));
    }
}

impl ShadowObserver for Probe {
    fn begin_trial(&mut self, trial: usize) {
        self.trial = trial;
        self.after_direct_reward = false;
    }

    fn before_act(&mut self, mut twins: Twins<'_>) {
        // The tags before the phase, carried (read only) to its end as the engine decays them.
        let end = twins.now_ms() + self.t_gen_ms;
        self.tags_before.clear();
        self.tags_before.extend_from_slice(twins.tags_at(end));
        self.lifetime_before = twins.lifetime_tag_sum(end + self.t_eval_ms, self.cycle_ms);
    }

    fn after_act(&mut self, mut twins: Twins<'_>, a_x: f64, _p: &[f64], r: f64) {
        let n_ac = twins.ring().len();
        let ceiling = twins.replica_tag_corr().unwrap_or(f64::NAN);
        self.corr.push((r, self.trial as f64, ceiling));
        if self.after_direct_reward && r.is_finite() && ceiling.is_finite() {
            self.corr_after_direct_reward.push((r, ceiling));
        }
        let scale = self.credit_scale;
        let pulse = twins.now_ms() + self.t_eval_ms;
        let lifetime = self.lifetime_scale * (twins.lifetime_tag_sum(pulse, self.cycle_ms) - self.lifetime_before);
        let c = twins.tags();
        let dc: Vec<f64> = c.iter().zip(&self.tags_before).map(|(a, b)| scale * (a - b)).collect();
        // This move's pairing, per action cell summed over place cells: ²r_i Σ_j r_j.
        let (profile, rates) = twins.rate.pairing();
        let r_sum = rates.iter().sum::<f64>();
        let pairing_rows: Vec<f64> = profile.iter().map(|&q| q * r_sum).collect();
        let sp = pairing_rows.iter().sum::<f64>();
        if sp > 0.0 {
            self.ratio.push(lifetime / sp);
        }
        Self::row_sums(&dc, n_ac, &mut self.scratch);
        self.tag_profile.add(twins.ring(), &self.scratch, a_x);
        self.trace_profile.add(twins.rate.ring(), &pairing_rows, a_x);
    }

    fn outcome(&mut self, outcome: &Outcome) {
        self.after_direct_reward = outcome.direct_reward;
    }
}

/// V1 over `plan.v1_seeds` replicates (streams of (`plan.seed`, r), the same trajectories as
/// `spikenav run --shadow` with those streams), `plan.v1_trials` each; `twin` is the rate
/// model the spiking model `cfg` is measured against, `edit` how the spiking agent is driven.
pub fn v1_tags_vs_traces(
    cfg: &ModelConfig,
    twin: &ModelConfig,
    edit: AgentEdit,
    plan: &ValidationPlan,
) -> Result<V1Series> {
    let runs: Vec<Probe> = (0..plan.v1_seeds)
        .into_par_iter()
        .map(|r| -> Result<Probe> {
            let run = RunId::new(plan.seed, r);
            let spiking = spiking_agent(cfg, run)?;
            let probe = Probe::new(cfg, twin, &spiking);
            let replica = SpikingAgent::replica(cfg, run);
            let mut agent = ShadowAgent::with_twin(spiking, twin, run, edit, probe).with_replica(replica);
            run_agent(&mut agent, cfg, run, plan.v1_trials, &mut NullRecorder, |_| {})?;
            Ok(agent.observer)
        })
        .collect::<Result<_>>()?;
    let mut s = V1Series::default();
    let n_ac = cfg.action_cells.n_ac;
    let (mut tag, mut trace) = (BumpProfile::new(n_ac), BumpProfile::new(n_ac));
    for p in runs {
        for (c, t, ceiling) in p.corr.into_iter().filter(|c| c.0.is_finite() && c.2.is_finite()) {
            s.corr.push(c);
            s.trial.push(t);
            s.corr_replica.push(ceiling);
        }
        s.credit_ratio.extend(p.ratio);
        for (c, ceiling) in p.corr_after_direct_reward {
            s.corr_after_direct_reward.push(c);
            s.corr_replica_after_direct_reward.push(ceiling);
        }
        s.centre_err_deg.extend(&p.tag_profile.centre_err_deg);
        tag.merge(&p.tag_profile);
        trace.merge(&p.trace_profile);
    }
    s.offset_deg = tag.offsets_deg();
    s.profile_tag = tag.profile();
    s.profile_trace = trace.profile();
    Ok(s)
}
