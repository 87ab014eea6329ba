//! Reward delay D (docs/model.md §9, `learning.dopamine_delay_ms`), both models: the dopamine of a move
//! acts D after δ is known, on the tags / trace as they are then; at the end of a trial the
//! agent rests until all of it has arrived, then the tags are cleared; η_s is that of D = 0.
//! (D = 0 is bit-identical to the code before the option: `scripts/same-runfiles.sh REV`.)

mod common;

use spikenav::rate::RateAgent;
use spikenav::rng::RunId;
use spikenav::spiking::dopamine_delay::PendingDopamine;
use spikenav::spiking::lateral::LateralRing;
use spikenav::spiking::network::{Network, Phase};
use spikenav::spiking::plasticity::PlasticSynapses;
use spikenav::spiking::poisson::PoissonPopulation;
use spikenav::spiking::{agent as sagent, SpikingAgent};
use spikenav::task::NullRecorder;
use spikenav::task::{Agent, Outcome};

const GOAL: Outcome = Outcome { position: [60.0, 60.0], reward: 1.0, terminal: true, direct_reward: true };
const STEP: Outcome = Outcome { position: [50.0, 52.0], reward: 0.0, terminal: false, direct_reward: false };

fn rel_close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    scale > 0.0 && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}

/// One move into the goal and no later tags: the pulse arrives D later on tags that have only
/// decayed, so Δw(D) = e^{−D/τ_c} Δw(0) synapse by synapse — in both models, and with a
/// non-terminal last move (a censored trial end) too. The spiking pulse keeps the η_s of
/// D = 0.
#[test]
fn one_move_then_rest_scales_the_weight_change_by_exp_minus_d_over_tau_c() {
    for tau_c in [448.142f64, 1950.0] {
        for last in [GOAL, STEP] {
            let (mut rate0, mut spiking0, mut eta0) = (Vec::new(), Vec::new(), 0.0);
            for d in [0.0f64, 100.0, 250.0, 1000.0, 3000.0] {
                let set = [format!("learning.tau_c_ms={tau_c}"), format!("learning.dopamine_delay_ms={d}")];
                let set: Vec<&str> = set.iter().map(String::as_str).collect();
                let want = (-d / tau_c).exp();
                let mut rec = NullRecorder;

                let cfg = common::rate_model_config(&set);
                let mut rate = RateAgent::new(&cfg, RunId::new(5, 0));
                let (n_w, n_pc) = (rate.weights().data.len(), rate.weights().n_pc);
                rate.set_weights(&vec![1e-3; n_w]);
                rate.begin_trial(1, false, &mut rec);
                rate.evaluate([55.0, 58.0], &mut rec);
                rate.act(0.4, &mut rec);
                let w_before = rate.weights().data.to_vec();
                rate.learn(&last, &mut rec);
                assert_eq!(rate.pending_dopamine(), usize::from(d > 0.0), "rate, D = {d}");
                rate.end_trial(&mut rec);
                assert_eq!(rate.pending_dopamine(), 0);
                let dw: Vec<f64> = rate.weights().data.iter().zip(&w_before).map(|(a, b)| a - b).collect();

                let cfg = common::spiking_model(&set);
                let mut sp = SpikingAgent::new(&cfg, RunId::new(5, 0));
                // Weights that make Q̂(s') − Q̂(s, a^x) non-zero for the non-terminal move.
                let w_before: Vec<f64> = (0..n_w).map(|k| 0.05 * (k % n_pc) as f64 / n_pc as f64).collect();
                sp.set_weights(&w_before);
                sp.begin_trial(1, false, &mut rec);
                sp.evaluate([55.0, 58.0], &mut rec);
                sp.act(0.4, &mut rec);
                let gen_end = sp.now_ms();
                assert!(sp.learn(&last, &mut rec).abs() > 1e-3);
                let known = sp.now_ms();
                assert_eq!(sp.pending_dopamine(), usize::from(d > 0.0), "spiking, D = {d}");
                sp.end_trial(&mut rec);
                assert_eq!(sp.pending_dopamine(), 0);
                assert_eq!(sp.now_ms(), known + d, "the agent rests until the pulse has arrived");
                let w: Vec<f64> = sp.weights().data.iter().zip(&w_before).map(|(a, b)| a - b).collect();
                // η_s as calibrated at D = 0: κ for the time from the end of the bump to δ̂.
                assert_eq!(sp.last_eta_s(), sp.eta_s(known - gen_end), "D = {d}");
                if d == 0.0 {
                    (rate0, spiking0, eta0) = (dw, w, sp.last_eta_s());
                    continue;
                }
                assert_eq!(sp.last_eta_s(), eta0, "η_s must not change with D");
                let scaled: Vec<f64> = rate0.iter().map(|x| x * want).collect();
                let worst = dw.iter().zip(&scaled).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                let top = scaled.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                assert!(
                    rel_close(&dw, &scaled, 1e-9),
                    "rate: Δw(D = {d}) ≠ e^(−D/τ_c) Δw(0), τ_c = {tau_c}, {last:?}: worst {worst:e} of {top:e}"
                );
                let scaled: Vec<f64> = spiking0.iter().map(|x| x * want).collect();
                assert!(
                    rel_close(&w, &scaled, 1e-9),
                    "spiking: Δw(D = {d}) ≠ e^(−D/τ_c) Δw(0), τ_c = {tau_c}: sum {} vs {}",
                    w.iter().sum::<f64>(),
                    scaled.iter().sum::<f64>()
                );
            }
        }
    }
}

/// The rate model with D = 250 ms (2.5 steps): δ_t is applied at step t + 2 with α^½ p_{t+2},
/// the trace of the later moves included; at the goal the two δs still pending are applied
/// while the agent rests (trace decaying by α per step, no new pairs), and only then is the
/// trace cleared.
#[test]
fn rate_model_applies_each_delta_to_the_trace_as_it_stands_d_later() {
    let cfg = common::rate_model_config(&["learning.dopamine_delay_ms=250"]);
    let mut agent = RateAgent::new(&cfg, RunId::new(9, 0));
    let alpha = agent.alpha();
    let eta = cfg.learning.eta;
    let n = agent.weights().data.len();
    let w0: Vec<f64> = (0..n).map(|k| 1e-3 * ((k * 37 % 101) as f64 / 101.0 - 0.3)).collect();
    agent.set_weights(&w0);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    let moves =
        [([30.0, 30.0], 0.7, [34.0, 33.0]), ([34.0, 33.0], 0.8, [38.0, 36.0]), ([38.0, 36.0], 0.6, [42.0, 39.0])];
    let (mut traces, mut deltas) = (Vec::new(), Vec::new());
    for (k, &(s, a, s_next)) in moves.iter().enumerate() {
        agent.evaluate(s, &mut rec);
        agent.act(a, &mut rec);
        traces.push(agent.trace().to_vec());
        let o = Outcome { position: s_next, reward: 0.0, terminal: false, direct_reward: false };
        deltas.push(agent.learn(&o, &mut rec));
        assert_eq!(agent.pending_dopamine(), (k + 1).min(2));
    }
    agent.evaluate([42.0, 39.0], &mut rec);
    agent.act(0.9, &mut rec);
    traces.push(agent.trace().to_vec());
    deltas.push(agent.learn(&GOAL, &mut rec));
    assert_eq!(agent.pending_dopamine(), 2, "δ_3 and δ_4 still on their way at the goal");
    agent.end_trial(&mut rec);
    assert!(agent.trace().iter().all(|&x| x == 0.0), "trace cleared after the goal's dopamine");
    // δ_t acts at t + 2.5 steps: δ_1 on α^½ p_3, δ_2 on α^½ p_4, then (resting after step 4)
    // δ_3 on α^{1.5} p_4 and δ_4 on α^{2.5} p_4.
    let on = [(0, 2, 0.5), (1, 3, 0.5), (2, 3, 1.5), (3, 3, 2.5)];
    let mut want = w0.clone();
    for (m, t, e) in on {
        for (w, p) in want.iter_mut().zip(&traces[t]) {
            *w += eta * deltas[m] * alpha.powf(e) * p;
        }
    }
    assert!(deltas.iter().all(|d| d.abs() > 1e-6), "{deltas:?}");
    let got = agent.weights().data.to_vec();
    let dw: Vec<f64> = got.iter().zip(&w0).map(|(a, b)| a - b).collect();
    let dw_want: Vec<f64> = want.iter().zip(&w0).map(|(a, b)| a - b).collect();
    assert!(rel_close(&dw, &dw_want, 1e-10), "weights after the rest differ from Σ η δ_t α^f p(t + D)");
}

/// A wall hit's δ clears the trace when it has acted (D later), not at the hit: its pairs
/// get the punishment, and the pairs added meanwhile are cleared with them.
#[test]
fn a_wall_hit_clears_the_trace_after_its_own_delayed_dopamine() {
    let cfg = common::rate_model_config(&["learning.dopamine_delay_ms=100"]);
    let mut agent = RateAgent::new(&cfg, RunId::new(9, 0));
    let (alpha, eta) = (agent.alpha(), cfg.learning.eta);
    let mut rec = NullRecorder;
    agent.begin_trial(1, false, &mut rec);
    agent.evaluate([2.0, 40.0], &mut rec);
    agent.act(std::f64::consts::PI, &mut rec);
    let wall = Outcome { position: [0.0, 40.0], reward: -0.2, terminal: false, direct_reward: true };
    assert_eq!(agent.learn(&wall, &mut rec), -0.2);
    assert!(agent.trace().iter().any(|&x| x > 0.0), "not cleared at the hit");
    let p1 = agent.trace().to_vec();
    agent.evaluate([0.0, 40.0], &mut rec);
    agent.act(0.0, &mut rec);
    let p2 = agent.trace().to_vec();
    agent.learn(&Outcome { position: [5.0, 40.0], reward: 0.0, terminal: false, direct_reward: false }, &mut rec);
    assert!(agent.trace().iter().all(|&x| x == 0.0), "cleared once the wall's dopamine has acted");
    let w = agent.weights().data.to_vec();
    let want: Vec<f64> = p2.iter().map(|p| eta * -0.2 * p).collect();
    assert!(rel_close(&w, &want, 1e-12));
    assert!(p2.iter().zip(&p1).any(|(b, a)| (b - alpha * a).abs() > 1e-3), "p2 holds the later move's pairs");
}

/// Spiking, two moves then the goal, D = 1 s: the two pulses still pending at the goal are
/// delivered (the agent rests) before the next trial clears the tags.
#[test]
fn spiking_pending_dopamine_at_the_goal_arrives_before_the_tags_are_cleared() {
    let cfg = common::spiking_model(&["learning.dopamine_delay_ms=1000"]);
    let mut a = SpikingAgent::new(&cfg, RunId::new(3, 0));
    a.set_weights(&vec![2e-3; a.weights().data.len()]);
    let mut rec = NullRecorder;
    a.begin_trial(1, false, &mut rec);
    a.evaluate([45.0, 50.0], &mut rec);
    a.act(0.7, &mut rec);
    a.learn(&Outcome { position: [49.0, 53.0], reward: 0.0, terminal: false, direct_reward: false }, &mut rec);
    a.evaluate([49.0, 53.0], &mut rec);
    a.act(0.7, &mut rec);
    a.learn(&GOAL, &mut rec);
    let t_goal = a.now_ms();
    assert_eq!(a.pending_dopamine(), 2);
    let before = a.weights().data.to_vec();
    let tags = a.tags().to_vec();
    a.end_trial(&mut rec);
    assert_eq!(a.pending_dopamine(), 0);
    assert_eq!(a.now_ms(), t_goal + 1000.0);
    let after = a.weights().data.to_vec();
    let moved = after.iter().zip(&before).filter(|(x, y)| x != y).count();
    let tagged = tags.iter().filter(|&&c| c != 0.0).count();
    assert!(moved > 0 && moved == tagged, "{moved} weights moved, {tagged} synapses tagged");
    a.begin_trial(2, false, &mut rec);
    assert!(a.tags().iter().all(|&c| c == 0.0));
    assert_eq!(a.weights().data.to_vec(), after, "clearing the tags moves no weight");
}

/// A pulse due inside a plastic phase acts on the tags at that moment, and the place-cell
/// spikes after it deliver the new weights: running one 100 ms phase with the pulse queued
/// 37.3 ms in gives what two phases (37.3 ms, pulse, 62.7 ms) give, and not what a pulse at
/// the start or at the end of the phase gives.
#[test]
fn a_pulse_inside_a_phase_acts_on_the_tags_at_its_time() {
    use rand::SeedableRng;
    let cfg = common::spiking_model(&[]);
    let s = cfg.spiking.as_ref().unwrap();
    let geometry = spikenav::cells::ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
    let place = spikenav::cells::PlaceCells::new(
        &cfg.place_cells,
        cfg.task.arena_cm,
        &mut RunId::new(1, 0).stream(spikenav::rng::Purpose::Layout),
    );
    let (n_ac, n_pc) = (geometry.len(), place.len());
    let lif = sagent::lif_params(s);
    let mut syn = PlasticSynapses::new(sagent::stdp_params(&cfg), n_ac, n_pc);
    syn.eta_s = 0.05;
    let ring = LateralRing::new(&geometry, s.ring_excitation_mv, s.ring_inhibition_mv, s.ring_width_deg);
    let mut net = Network::new(
        spikenav::spiking::lif::LifPopulation::new(lif.clone(), n_ac),
        PoissonPopulation::new(n_pc),
        syn,
        ring,
        2.0,
    );
    let w0: Vec<f64> = (0..n_ac * n_pc).map(|k| 0.2 * ((k * 31 % 17) as f64 / 17.0 - 0.5)).collect();
    net.syn.set_weights(0.0, &w0);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
    let rates = place.rates([40.0, 40.0]);
    // 5 kHz peak (a test of event order, not a physiological rate): ≈7 place-cell spikes in
    // every step, so that some follow the pulse within its step.
    net.pcs.set_rates(0.0, rates.iter().map(|r| 5000.0 * r), &mut rng);
    net.lif.set_uniform_drive(lif.drive_for_rate_mv(80.0));
    let phase = |steps| Phase { steps, pc_spikes: true, pc_current: true, lateral: false, plastic: true };
    // Tags from an earlier phase, so that a pulse anywhere moves weights.
    net.run_phase(&phase(300), &mut rng);
    let t0 = net.now_ms;
    let pulse = |t| PendingDopamine { due_ms: t, delta: 0.8, eta_s: 0.05, learn: true, clears_tags: false };
    let currents = |n: &Network| n.lif.i_syn.iter().map(|&c| c as f64).collect::<Vec<f64>>();
    let run = |mut net: Network, mut rng: rand_xoshiro::Xoshiro256PlusPlus, t: f64| {
        net.dopamine.push(pulse(t));
        net.run_phase(&phase(1000), &mut rng);
        assert!(net.dopamine.is_empty());
        (net.syn.weights(), currents(&net))
    };
    // 37.3 ms in: the tags then; 99 ms in: the currents of the last millisecond's spikes.
    for k in [373usize, 990] {
        let due = t0 + k as f64 * s.dt_ms;
        let (queued, queued_i) = run(net.clone(), rng.clone(), due);
        let (mut split, mut rng2) = (net.clone(), rng.clone());
        split.run_phase(&phase(k), &mut rng2);
        split.syn.dopamine(due, 0.8);
        split.run_phase(&phase(1000 - k), &mut rng2);
        let (reference, reference_i) = (split.syn.weights(), currents(&split));
        let dw: Vec<f64> = reference.iter().zip(&w0).map(|(a, b)| a - b).collect();
        assert!(dw.iter().any(|&w| w.abs() > 1e-6));
        assert!(rel_close(&queued, &reference, 1e-12), "pulse at {k} steps ≠ the split-phase reference");
        // The same operations in the same order: the currents agree bit for bit.
        assert_eq!(queued_i, reference_i, "currents after a pulse at {k} steps differ");
        for wrong in [t0, t0 + 1000.0 * s.dt_ms] {
            let (other, _) = run(net.clone(), rng.clone(), wrong);
            assert!(!rel_close(&other, &reference, 1e-3), "a pulse at {wrong} ms gives the same weights");
        }
    }
}
