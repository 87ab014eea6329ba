//! Action cells and place cells against their closed forms: the LIF f–I curve under constant
//! input, and Poisson place-cell counts against ρ_max · r_j · T.

mod common;

use spikenav::cells::PlaceCells;
use spikenav::rng::{stream, Purpose};
use spikenav::spiking::agent::lif_params;
use spikenav::spiking::lif::LifPopulation;
use spikenav::spiking::poisson::PoissonPopulation;

#[test]
fn lif_rate_under_constant_drive_matches_closed_form_f_i_curve() {
    let cfg = common::spiking_model(&[]);
    let p = lif_params(cfg.spiking.as_ref().unwrap());
    // Drives from just above rheobase to ~300 Hz, one cell each.
    let drives: Vec<f64> = [5.0, 20.0, 50.0, 100.0, 150.0, 300.0].iter().map(|&f| p.drive_for_rate_mv(f)).collect();
    let mut pop = LifPopulation::new(p.clone(), drives.len());
    pop.set_drive(&drives);
    let seconds = 20.0;
    let steps = (seconds * 1000.0 / p.dt_ms) as usize;
    let mut counts = vec![0usize; drives.len()];
    let mut spiked = Vec::new();
    for _ in 0..steps {
        spiked.clear();
        pop.step(&mut spiked);
        for &i in &spiked {
            counts[i as usize] += 1;
        }
    }
    for (k, &mu) in drives.iter().enumerate() {
        let want = p.rate_hz(mu);
        let got = counts[k] as f64 / seconds;
        // Spikes are detected at step ends: the period is late by < dt, i.e. < dt·f relative.
        let tol = want * want * p.dt_ms / 1000.0 + 1.0 / seconds;
        assert!((got - want).abs() <= tol, "drive {mu:.2} mV: {got:.2} Hz simulated vs {want:.2} Hz closed form");
    }
    // Below rheobase: silent.
    let mut silent = LifPopulation::new(p.clone(), 1);
    silent.set_uniform_drive(p.rheobase_mv() - 0.5);
    let mut n = 0;
    for _ in 0..steps {
        spiked.clear();
        silent.step(&mut spiked);
        n += spiked.len();
    }
    assert_eq!(n, 0);
}

#[test]
fn random_phases_give_unbiased_counts_in_a_window() {
    // With membrane phases redrawn uniformly, the mean count in T is f·T (docs/model.md §4 evaluation).
    let cfg = common::spiking_model(&[]);
    let p = lif_params(cfg.spiking.as_ref().unwrap());
    let mu = p.drive_for_rate_mv(100.0);
    let n = 2000;
    let mut pop = LifPopulation::new(p.clone(), n);
    pop.set_uniform_drive(mu);
    let mut rng = stream(1, 0, Purpose::Aux);
    pop.reset_phases(mu, &mut rng);
    let steps = (50.0 / p.dt_ms) as usize;
    let mut total = 0usize;
    let mut spiked = Vec::new();
    for _ in 0..steps {
        spiked.clear();
        pop.step(&mut spiked);
        total += spiked.len();
    }
    let mean = total as f64 / n as f64;
    // Discrete-time rate (period rounded up to the grid) times T; counts are 4 or 5 (sd ≤ 0.5).
    let want = 1000.0 / (1000.0 / p.rate_hz(mu) + p.dt_ms / 2.0) * 0.05;
    assert!((mean - want).abs() < 5.0 * 0.5 / (n as f64).sqrt() + 0.03, "mean count {mean} vs {want}");
}

#[test]
fn poisson_place_cell_counts_match_rho_max_r_t() {
    let cfg = common::spiking_model(&[]);
    let mut layout = stream(1, 0, Purpose::Layout);
    let place = PlaceCells::new(&cfg.place_cells, cfg.task.arena_cm, &mut layout);
    let pos = [30.0, 42.0];
    let r = place.rates(pos);
    let rho = cfg.place_cells.rho_max_hz;
    let mut pcs = PoissonPopulation::new(place.len());
    let mut rng = stream(2, 0, Purpose::Spikes);
    // 200 phases of 50 ms, the rates reset (redrawn) at every phase start as in the agent.
    let (phases, t_phase) = (200, 50.0);
    let mut counts = vec![0.0; place.len()];
    let mut out = Vec::new();
    let mut last = 0.0;
    for k in 0..phases {
        let t0 = k as f64 * t_phase;
        pcs.set_rates(t0, r.iter().map(|x| rho * x), &mut rng);
        out.clear();
        pcs.spikes_before(t0 + t_phase, &mut rng, &mut out);
        for &(t, j) in &out {
            assert!(t >= t0 && t < t0 + t_phase && t >= last, "spikes in time order within the phase");
            last = t;
            counts[j as usize] += 1.0;
        }
    }
    let t_s = phases as f64 * t_phase / 1000.0;
    let mut chi2 = 0.0;
    let mut dof = 0;
    for (j, &c) in counts.iter().enumerate() {
        let want = rho * r[j] * t_s;
        assert!((c - want).abs() <= 5.0 * want.sqrt() + 1.0, "cell {j}: {c} spikes vs {want:.1}");
        if want > 5.0 {
            chi2 += (c - want).powi(2) / want;
            dof += 1;
        }
    }
    // χ² over the well-driven cells: mean dof, sd √(2 dof).
    assert!(dof > 10);
    assert!((chi2 - dof as f64).abs() < 5.0 * (2.0 * dof as f64).sqrt(), "χ² = {chi2:.1} for {dof} cells");
    let total: f64 = counts.iter().sum();
    let want: f64 = r.iter().map(|x| rho * x * t_s).sum();
    assert!((total - want).abs() < 5.0 * want.sqrt());
}
