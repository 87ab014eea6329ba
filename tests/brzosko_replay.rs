//! Step-for-step agreement of spikenav's Brzosko et al. 2017 with its original MATLAB code run
//! in GNU Octave (docs/brzosko2017.md, "Agreement with the original"). The original was run by
//! `scripts/brzosko-reference.py` (commands in tests/data/brzosko2017/README.md), which recorded
//! for chosen trials Octave's generator state at the trial's start and end, its first draws,
//! the weights at the trial's start and the trajectory: position every step, membrane
//! potentials every 20th step, every spike, eligibility and weights at a few steps and the
//! weights after dopamine. This test starts spikenav's model from the same weights, feeds it
//! the same draws (Octave's MT19937 replayed from the recorded state, checked against the
//! recorded draws and the end state) and compares the whole trial.

use spikenav::brzosko::draws::{OctaveMt, Uniforms};
use spikenav::brzosko::{BrzoskoModel, StepObserver, StepView};
use spikenav::config::ModelConfig;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Largest differences allowed (absolute): rounding only. The original sums each neuron's
/// input per synapse and decays every eligibility value every step; spikenav sums per neuron
/// and decays eligibility in closed form, so the last bits differ.
const TOL_POSITION: f64 = 1e-9;
const TOL_U_MV: f64 = 1e-9;
const TOL_ELIGIBILITY: f64 = 1e-9;
const TOL_WEIGHT: f64 = 1e-9;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/brzosko2017")
}

fn f64s(p: &Path) -> Vec<f64> {
    let b = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
}

fn u32s(p: &Path) -> Vec<u32> {
    let b = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    b.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// One recorded trial of the original.
struct Recorded {
    trial: usize,
    ach: bool,
    steps: usize,
    t_rew: usize,
    state0: Vec<u32>,
    state1: Vec<u32>,
    draws: Vec<f64>,
    w_start: Vec<f64>,
    pos: Vec<f64>,
    u: Vec<f64>,
    u_every: usize,
    x_spikes: BTreeSet<(u32, u32)>,
    y_spikes: BTreeSet<(u32, u32)>,
    /// (step, eligibility, weights).
    samples: Vec<(usize, Vec<f64>, Vec<f64>)>,
    w_end: Vec<f64>,
}

fn load(dir: &Path, trial: usize) -> Recorded {
    let p = |ext: &str| dir.join(format!("t{trial}.{ext}"));
    let meta: Vec<usize> =
        std::fs::read_to_string(p("meta")).unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
    let pairs = |v: Vec<u32>| v.chunks_exact(2).map(|c| (c[0], c[1] - 1)).collect::<BTreeSet<_>>();
    let ew = f64s(&p("ew"));
    let n = 40 * 121;
    let samples =
        ew.chunks_exact(1 + 2 * n).map(|c| (c[0] as usize, c[1..1 + n].to_vec(), c[1 + n..].to_vec())).collect();
    let u_every: usize = std::fs::read_to_string(dir.join("u_every")).unwrap().trim().parse().unwrap();
    Recorded {
        trial: meta[0],
        ach: meta[1] == 1,
        steps: meta[2],
        t_rew: meta[3],
        state0: u32s(&p("state0")),
        state1: u32s(&p("state1")),
        draws: f64s(&p("draws")),
        w_start: f64s(&p("wstart")),
        pos: f64s(&p("pos")),
        u: f64s(&p("u")),
        u_every,
        x_spikes: pairs(u32s(&p("xspk"))),
        y_spikes: pairs(u32s(&p("yspk"))),
        samples,
        w_end: f64s(&p("wend")),
    }
}

/// What spikenav did, step by step.
#[derive(Default)]
struct Trace {
    u_every: usize,
    sample_steps: BTreeSet<usize>,
    pos: Vec<f64>,
    u: Vec<f64>,
    x_spikes: BTreeSet<(u32, u32)>,
    y_spikes: BTreeSet<(u32, u32)>,
    samples: Vec<(usize, Vec<f64>, Vec<f64>)>,
}

impl StepObserver for Trace {
    fn step(&mut self, v: &StepView, m: &BrzoskoModel) {
        let n = v.n as usize;
        self.pos.extend_from_slice(&v.position);
        if n.is_multiple_of(self.u_every) {
            self.u.extend_from_slice(&m.neurons.u);
        }
        self.x_spikes.extend(v.pc_spikes.iter().map(|&i| (v.n, i as u32)));
        self.y_spikes.extend(v.an_spikes.iter().map(|&j| (v.n, j as u32)));
        if self.sample_steps.contains(&n) {
            self.samples.push((n, m.rule.eligibility(), m.rule.w.clone()));
        }
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The agreement of one recorded trial.
struct Agreement {
    label: String,
    steps: usize,
    rewarded: bool,
    pos: f64,
    u: f64,
    eligibility: f64,
    weights: f64,
    spike_mismatches: usize,
    spikes: usize,
}

fn replay(rec: &Recorded) -> Agreement {
    let model_file = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/brzosko2017.toml");
    let cfg = ModelConfig::load(&model_file, &[format!("brzosko.plasticity.ach={}", rec.ach)]).unwrap();
    let mut model = BrzoskoModel::new(cfg.brzosko.as_ref().unwrap());
    model.rule.set_weights(&rec.w_start);
    let mut mt = OctaveMt::from_state(&rec.state0);
    let mut first = vec![0.0; rec.draws.len()];
    mt.clone().fill(&mut first);
    assert_eq!(first, rec.draws, "trial {}: the replayed generator gives Octave's draws", rec.trial);
    let mut trace =
        Trace { u_every: rec.u_every, sample_steps: rec.samples.iter().map(|s| s.0).collect(), ..Default::default() };
    let out = model.run_trial(rec.trial, &mut mt, &mut trace);
    assert_eq!(out.steps as usize, rec.steps, "trial {}: steps", rec.trial);
    let rewarded = rec.t_rew < 15000;
    assert_eq!(
        out.time_to_goal_ms.map(|t| t as usize),
        rewarded.then_some(rec.t_rew),
        "trial {}: time of reward",
        rec.trial
    );
    assert_eq!(mt.state(), rec.state1, "trial {}: the generator consumed exactly the original's draws", rec.trial);
    let mismatch = |a: &BTreeSet<(u32, u32)>, b: &BTreeSet<(u32, u32)>| a.symmetric_difference(b).count();
    let mut e = 0.0f64;
    let mut w = max_diff(&model.rule.w, &rec.w_end);
    assert_eq!(trace.samples.len(), rec.samples.len());
    for ((s, es, ws), (s2, e2, w2)) in trace.samples.iter().zip(&rec.samples) {
        assert_eq!(s, s2);
        e = e.max(max_diff(es, e2));
        w = w.max(max_diff(ws, w2));
    }
    Agreement {
        label: format!("{} trial {}", if rec.ach { "+ACh" } else { "−ACh" }, rec.trial),
        steps: rec.steps,
        rewarded,
        pos: max_diff(&trace.pos, &rec.pos),
        u: max_diff(&trace.u, &rec.u),
        eligibility: e,
        weights: w,
        spike_mismatches: mismatch(&trace.x_spikes, &rec.x_spikes) + mismatch(&trace.y_spikes, &rec.y_spikes),
        spikes: rec.x_spikes.len() + rec.y_spikes.len(),
    }
}

#[test]
fn brzosko2017_agrees_with_the_original_step_for_step() {
    let mut rows = Vec::new();
    for (cond, trials) in [("ach1", &[1, 2, 21][..]), ("ach0", &[1, 2][..])] {
        for &k in trials {
            rows.push(replay(&load(&data().join(cond), k)));
        }
    }
    println!("| trial | steps | rewarded | max |Δx| (a.u.) | max |Δu| (mV) | max |Δe| | max |Δw| | spike mismatches / spikes |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} / {} |",
            r.label,
            r.steps,
            if r.rewarded { "yes" } else { "no" },
            r.pos,
            r.u,
            r.eligibility,
            r.weights,
            r.spike_mismatches,
            r.spikes
        );
    }
    assert!(rows.iter().filter(|r| r.label.starts_with('+')).count() >= 2);
    assert!(rows.iter().filter(|r| r.label.starts_with('−')).count() >= 2);
    for r in &rows {
        assert_eq!(r.spike_mismatches, 0, "{}: spikes differ from the original's", r.label);
        assert!(r.pos <= TOL_POSITION, "{}: position differs by {:e}", r.label, r.pos);
        assert!(r.u <= TOL_U_MV, "{}: membrane potential differs by {:e} mV", r.label, r.u);
        assert!(r.eligibility <= TOL_ELIGIBILITY, "{}: eligibility differs by {:e}", r.label, r.eligibility);
        assert!(r.weights <= TOL_WEIGHT, "{}: weights differ by {:e}", r.label, r.weights);
    }
}
