//! STDP tags: mean growth under independent Poisson pre/post trains against the pair-based
//! closed form, with and without the LTD term; closed-form decay against a per-dt reference.

use spikenav::config::spiking::DopamineMode;
use spikenav::rng::{stream, Purpose};
use spikenav::spiking::plasticity::{PlasticSynapses, StdpParams, TagKernel};
use spikenav::spiking::poisson::PoissonPopulation;

fn params(a_minus: f64, tau_c_ms: f64) -> StdpParams {
    StdpParams {
        a_plus: 1.0,
        a_minus,
        tau_plus_ms: 20.0,
        tau_minus_ms: 20.0,
        tau_c_ms,
        kernel: TagKernel::Exponential,
        dopamine: DopamineMode::Pulse,
        tau_d_ms: 200.0,
        dopamine_baseline: 0.0,
        weight_bounds: None,
    }
}

/// Mean tag of independent Poisson trains (n_post × n_pre synapses) over T, averaged over the
/// sample times `samples_ms` (or at T when empty).
fn mean_tag(p: StdpParams, nu_pre: f64, nu_post: f64, t_ms: f64, seed: u64, samples_ms: &[f64]) -> f64 {
    let (n_post, n_pre) = (40, 40);
    let mut syn = PlasticSynapses::new(p, n_post, n_pre);
    let mut rng = stream(seed, 0, Purpose::Aux);
    let mut pre = PoissonPopulation::new(n_pre);
    let mut post = PoissonPopulation::new(n_post);
    pre.set_rates(0.0, vec![nu_pre; n_pre], &mut rng);
    post.set_rates(0.0, vec![nu_post; n_post], &mut rng);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    pre.spikes_before(t_ms, &mut rng, &mut a);
    post.spikes_before(t_ms, &mut rng, &mut b);
    // Merge the two trains in time order.
    let (mut i, mut k) = (0, 0);
    let mut next_sample = 0;
    let mut sampled = Vec::new();
    while i < a.len() || k < b.len() {
        let t_next = match (a.get(i), b.get(k)) {
            (Some(x), Some(y)) => x.0.min(y.0),
            (Some(x), None) => x.0,
            (None, Some(y)) => y.0,
            (None, None) => unreachable!(),
        };
        while next_sample < samples_ms.len() && samples_ms[next_sample] <= t_next {
            let tags = syn.tags_at(samples_ms[next_sample]);
            sampled.push(tags.iter().sum::<f64>() / tags.len() as f64);
            next_sample += 1;
        }
        if k == b.len() || (i < a.len() && a[i].0 <= b[k].0) {
            syn.on_pre_spike(a[i].1 as usize, a[i].0, true);
            i += 1;
        } else {
            syn.on_post_spike(b[k].1 as usize, b[k].0, true);
            k += 1;
        }
    }
    if !sampled.is_empty() {
        return sampled.iter().sum::<f64>() / sampled.len() as f64;
    }
    let tags = syn.tags_at(t_ms);
    tags.iter().sum::<f64>() / tags.len() as f64
}

#[test]
fn ltp_tag_growth_matches_a_plus_tau_plus_nu_pre_nu_post_t() {
    let (nu_pre, nu_post, t) = (20.0, 30.0, 20_000.0);
    // τ_c far longer than T: no decay to speak of (checked separately below).
    let got = mean_tag(params(0.0, 1e12), nu_pre, nu_post, t, 1, &[]);
    let want = 1.0 * 20.0 * (nu_pre / 1000.0) * (nu_post / 1000.0) * t;
    assert!((got - want).abs() < 0.03 * want, "mean tag {got:.3} vs A+·τ+·ν_pre·ν_post·T = {want:.3}");
}

#[test]
fn ltd_term_subtracts_a_minus_tau_minus_nu_pre_nu_post_t() {
    let (nu_pre, nu_post, t) = (20.0, 30.0, 20_000.0);
    let got = mean_tag(params(0.5, 1e12), nu_pre, nu_post, t, 2, &[]);
    let want = (1.0 * 20.0 - 0.5 * 20.0) * (nu_pre / 1000.0) * (nu_post / 1000.0) * t;
    assert!((got - want).abs() < 0.05 * want, "mean tag {got:.3} vs (A+τ+ − A−τ−)·ν·ν·T = {want:.3}");
}

#[test]
fn mean_tag_with_decay_matches_its_stationary_value() {
    // With decay, the stationary mean tag is (A+τ+) ν_pre ν_post τ_c.
    let (nu_pre, nu_post, tau_c) = (20.0, 30.0, 500.0);
    // Samples 1 s apart from 4 s on: past the transient, nearly independent (τ_c = 0.5 s).
    let samples: Vec<f64> = (4..40).map(|k| k as f64 * 1000.0).collect();
    let got = mean_tag(params(0.0, tau_c), nu_pre, nu_post, 40_000.0, 3, &samples);
    let want = 20.0 * (nu_pre / 1000.0) * (nu_post / 1000.0) * tau_c;
    assert!((got - want).abs() < 0.05 * want, "stationary tag {got:.4} vs {want:.4}");
}

#[test]
fn closed_form_decay_equals_per_dt_reference() {
    let p = params(0.3, 450.0);
    let (n_post, n_pre, dt) = (5, 7, 0.1);
    let mut syn = PlasticSynapses::new(p.clone(), n_post, n_pre);
    let mut rng = stream(4, 0, Purpose::Aux);
    let (mut x, mut y, mut c) = (vec![0.0; n_pre], vec![0.0; n_post], vec![0.0; n_post * n_pre]);
    let (ex, ey, ec) = ((-dt / p.tau_plus_ms).exp(), (-dt / p.tau_minus_ms).exp(), (-dt / p.tau_c_ms).exp());
    use rand::Rng;
    let steps = 300_000; // 30 s, past several rebases of the pre/post traces
    for k in 1..=steps {
        let t = k as f64 * dt;
        x.iter_mut().for_each(|v| *v *= ex);
        y.iter_mut().for_each(|v| *v *= ey);
        c.iter_mut().for_each(|v| *v *= ec);
        if rng.gen::<f64>() < 0.01 {
            let j = rng.gen_range(0..n_pre);
            for i in 0..n_post {
                c[i * n_pre + j] -= p.a_minus * y[i];
            }
            x[j] += 1.0;
            syn.on_pre_spike(j, t, true);
        }
        if rng.gen::<f64>() < 0.01 {
            let i = rng.gen_range(0..n_post);
            for j in 0..n_pre {
                c[i * n_pre + j] += p.a_plus * x[j];
            }
            y[i] += 1.0;
            syn.on_post_spike(i, t, true);
        }
        if k % 50_000 == 0 {
            let tags = syn.tags_at(t).to_vec();
            for (a, b) in tags.iter().zip(&c) {
                assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "t = {t}: {a} vs {b}");
            }
        }
    }
}
