//! Validation of the spiking model against the rate model it implements (docs/model.md §4, V1–V5).
//! Each figure is computed from real runs, printed beside its tolerance and stored as an
//! attribute of `/validation`, with the curves and per-step series as datasets (layout in
//! `analysis/VALIDATION_LAYOUT.md`).
//!
//! It reaches the models through their public interface only: the [`Agent`] trait, the
//! shadow pair and the spiking agent's read-outs (tags, bump rates, frozen weights). Its
//! sweeps (V1's shadow runs, V2's training runs, V4/V5's learning runs) are experiment plans
//! run in memory by the experiment engine ([`crate::experiment::run_in_memory`]); agents
//! outside a sweep (V2's frozen spiking agents, V3's) come from the same builder
//! ([`crate::simulation`]).

pub mod figures;
pub mod output;

pub use figures::{Figure, ValidationReport};

use crate::cells::action::{angle_diff, circular_distance};
use crate::config::{ModelConfig, ModelKind};
use crate::experiment::config::{ExperimentFile, ModelEntry, RecordingOptions, ReportOptions};
use crate::experiment::{run_in_memory, Experiment, Plan};
use crate::rng::{Purpose, RunId};
use crate::simulation::spiking_agent;
use crate::stats::{mean, quantile};
use crate::task::map::sample_points;
use crate::task::{Agent, Arena, MemoryRecorder, NavigationMap, NullRecorder, TrialSummary};
use anyhow::Result;
use rand::Rng;
use std::f64::consts::TAU;

/// How much work each figure gets.
#[derive(Debug, Clone)]
pub struct ValidationPlan {
    /// Base seed; replicate r uses the streams of (seed, r).
    pub seed: u64,
    /// V1: shadow runs (seeds × trials).
    pub v1_seeds: u64,
    pub v1_trials: usize,
    /// V2: rate-trained weight matrices frozen into both models, and the trials that train them.
    pub v2_seeds: u64,
    pub v2_training_trials: usize,
    /// V3: generalisation phases sampled at random positions and actions.
    pub v3_samples: usize,
    /// V4/V5: learning runs per model (seeds × trials); maps after `v5_trials`.
    pub v4_seeds: u64,
    pub v4_trials: usize,
    pub v5_trials: [usize; 2],
}

impl ValidationPlan {
    /// Fits in a minute on two cores; part of the test suite.
    pub fn quick() -> Self {
        Self {
            seed: 2003,
            v1_seeds: 6,
            v1_trials: 15,
            v2_seeds: 5,
            v2_training_trials: 30,
            v3_samples: 1000,
            v4_seeds: 20,
            v4_trials: 50,
            v5_trials: [10, 50],
        }
    }

    /// What the README cites.
    pub fn full() -> Self {
        Self {
            seed: 2003,
            v1_seeds: 50,
            v1_trials: 50,
            v2_seeds: 20,
            v2_training_trials: 30,
            v3_samples: 10000,
            v4_seeds: 100,
            v4_trials: 50,
            v5_trials: [10, 50],
        }
    }
}

/// Per-step and per-point series behind the figures (for `--out` and `analysis/compare.py`).
#[derive(Debug, Clone, Default)]
pub struct ValidationSeries {
    pub v1_corr: Vec<f64>,
    /// Trial number of each V1 step.
    pub v1_trial: Vec<f64>,
    /// The trial after which V5's judged map error is taken.
    pub v5_after_trial: usize,
    pub v2_angle_deg: Vec<f64>,
    /// Mean bump rate (Hz) vs offset from a^x (deg), and the fitted curve.
    pub v3_offset_deg: Vec<f64>,
    pub v3_rate_hz: Vec<f64>,
    pub v3_centre_err_deg: Vec<f64>,
    /// seeds × trials, row-major.
    pub v4_latency_rate: Vec<f64>,
    pub v4_latency_spiking: Vec<f64>,
    pub v4_optimal: Vec<f64>,
    pub v4_shape: (usize, usize),
    /// V6 per block of [`figures::CRITERION_WINDOW`] trials: first trial of the block, the
    /// fraction of evaluations with an undefined greedy direction (rate, spiking), and for the
    /// spiking model the mean fraction of cells at exactly the baseline count and at the
    /// read-out's floor or ceiling.
    pub v6_block_first_trial: Vec<f64>,
    pub v6_undefined_rate: Vec<f64>,
    pub v6_undefined_spiking: Vec<f64>,
    pub v6_at_baseline: Vec<f64>,
    pub v6_floor_or_ceiling: Vec<f64>,
    /// V4 per seed: spiking − rate trials to criterion (paired seeds).
    pub v4_ttc_difference: Vec<f64>,
    /// Final maps of replicate 0 of each model.
    pub v5_map_rate: Option<NavigationMap>,
    pub v5_map_spiking: Option<NavigationMap>,
}

/// One validation stage as an experiment plan: `models` (name, the kind `cfg` is run as, shadow)
/// of `cfg`, replicates r = 0..`seeds` with the streams of (`plan.seed`, `first_run_index` + r),
/// `trials` each, `recording` applied as an experiment's `[recording]`.
fn stage_plan(
    cfg: &ModelConfig,
    plan: &ValidationPlan,
    models: &[(&str, ModelKind, bool)],
    (seeds, trials, first_run_index): (u64, usize, u64),
    recording: RecordingOptions,
) -> Result<Plan> {
    let entries = models.iter().map(|&(name, kind, shadow)| {
        let mut m = cfg.clone();
        m.model.kind = kind;
        let entry = ModelEntry {
            name: name.into(),
            path: None,
            text: Some(m.to_toml_string()),
            set: toml::Table::new(),
            shadow,
        };
        toml::Value::try_from(entry).expect("a model entry serialises")
    });
    let file = ExperimentFile {
        name: "validate".into(),
        description: String::new(),
        seed: plan.seed,
        seeds: seeds as usize,
        trials,
        set: toml::Table::new(),
        recording,
        report: ReportOptions::default(),
        axis: Vec::new(),
        tune: None,
        models: entries.collect(),
    };
    Ok(Plan::new(Experiment::resolve(file, std::path::Path::new("."))?)?.with_first_run_index(first_run_index))
}

/// Runs in parallel on the global pool's threads (as many as `RAYON_NUM_THREADS` or the CPUs).
fn jobs() -> usize {
    rayon::current_num_threads()
}

/// V1: correlation of tags and traces along the spiking agent's own trajectories.
/// Returns (correlation, trial) per step with a finite correlation.
pub fn v1_tags_vs_traces(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<f64>, Vec<f64>)> {
    let stage = stage_plan(
        cfg,
        plan,
        &[("spiking", ModelKind::Spiking, true)],
        (plan.v1_seeds, plan.v1_trials, 0),
        RecordingOptions::default(),
    )?;
    let per_seed = run_in_memory(&stage, jobs(), |_, out| {
        let rec = &out.recorder;
        Ok(rec
            .shadow_steps
            .iter()
            .zip(&rec.steps)
            .map(|(sh, s)| (sh.corr_tag_trace, s.trial as f64))
            .collect::<Vec<_>>())
    })?;
    Ok(per_seed.into_iter().flatten().filter(|c| c.0.is_finite()).unzip())
}

/// V2: the same rate-trained weights frozen into both models; angle between their greedy
/// directions over the navigation-map grid. The training runs are replicates 1000… (streams
/// of their own).
pub fn v2_readout(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<Vec<f64>> {
    let arena = Arena::new(&cfg.task);
    let points = sample_points(&arena, cfg.navigation_map.n_per_side);
    let stage = stage_plan(
        cfg,
        plan,
        &[("rate", ModelKind::Rate, false)],
        (plan.v2_seeds, plan.v2_training_trials, 1000),
        RecordingOptions::default(),
    )?;
    let per_seed = run_in_memory(&stage, jobs(), |run, out| {
        let mut rate = out.agent;
        let mut spiking = spiking_agent(cfg, run.run_id)?;
        spiking.set_weights(&rate.weights().data);
        spiking.set_learning_frozen(true);
        Ok(points
            .iter()
            .map(|&p| match (rate.greedy_direction(p), spiking.greedy_direction(p)) {
                (Some(a), Some(b)) => circular_distance(a, b).to_degrees(),
                _ => 90.0,
            })
            .collect::<Vec<_>>())
    })?;
    Ok(per_seed.into_iter().flatten().collect())
}

/// V3: the generalisation bump. Returns (offsets deg, mean rate Hz per offset bin, per-sample
/// centre errors deg).
pub fn v3_bump(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let run = RunId::new(plan.seed, 2000);
    let mut agent = spiking_agent(cfg, run)?;
    agent.set_learning_frozen(true);
    let mut rng = run.stream(Purpose::Aux);
    let arena = Arena::new(&cfg.task);
    let ring = crate::cells::ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
    let mut bump = BumpProfile::new(ring.len());
    let mut rec = NullRecorder;
    for k in 0..plan.v3_samples {
        agent.begin_trial(k + 1, false, &mut rec);
        let pos = arena.random_start(&mut rng);
        agent.evaluate(pos, &mut rec);
        let a_x = rng.gen::<f64>() * TAU;
        agent.act(a_x, &mut rec);
        bump.add(&ring, agent.last_bump_rates(), a_x);
    }
    Ok((bump.offsets_deg(), bump.profile(), bump.centre_err_deg))
}

/// The generalisation bump aligned on a^x, accumulated over phases: rates binned by each cell's
/// offset from a^x (one bin per cell spacing), and the centre error of each phase's population
/// vector (180° where it is undefined). V3, `tests/spiking_bump.rs` and `examples/bump_figures`
/// all measure the bump with it.
#[derive(Debug, Clone)]
pub struct BumpProfile {
    sum: Vec<f64>,
    count: Vec<usize>,
    /// Per phase: |centre − a^x| (deg).
    pub centre_err_deg: Vec<f64>,
}

impl BumpProfile {
    pub fn new(n_ac: usize) -> Self {
        Self { sum: vec![0.0; n_ac], count: vec![0; n_ac], centre_err_deg: Vec::new() }
    }

    fn bin_rad(&self) -> f64 {
        TAU / self.sum.len() as f64
    }

    /// Add one phase's rates (Hz per action cell) around `a_x`; returns the bump's centre.
    pub fn add(&mut self, ring: &crate::cells::ActionRing, rates_hz: &[f64], a_x: f64) -> Option<f64> {
        let centre = ring.population_vector(rates_hz);
        self.centre_err_deg.push(centre.map_or(180.0, |c| circular_distance(c, a_x).to_degrees()));
        let (n, bin) = (self.sum.len(), self.bin_rad());
        for (i, &r) in rates_hz.iter().enumerate() {
            let d = angle_diff(ring.preferred(i), a_x);
            let b = (((d + std::f64::consts::PI) / bin).round() as usize) % n;
            self.sum[b] += r;
            self.count[b] += 1;
        }
        centre
    }

    /// The offset (deg) of each bin from a^x.
    pub fn offsets_deg(&self) -> Vec<f64> {
        let bin = self.bin_rad();
        (0..self.sum.len()).map(|b| (b as f64 * bin - std::f64::consts::PI).to_degrees()).collect()
    }

    /// Mean rate (Hz) per bin.
    pub fn profile(&self) -> Vec<f64> {
        self.sum.iter().zip(&self.count).map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 }).collect()
    }
}

/// Fit `b + A·exp(−Δ²/2σ²)` to a profile: grid search over σ (0.1° steps), (b, A) by linear
/// least squares. Returns (σ in deg, centre offset in deg from a moment of the fit residual-free
/// peak, b, A).
pub fn fit_gaussian(offsets_deg: &[f64], rates: &[f64]) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN, 0.0, 0.0);
    let mut sigma = 2.0;
    while sigma <= 120.0 {
        let g: Vec<f64> = offsets_deg.iter().map(|d| (-d * d / (2.0 * sigma * sigma)).exp()).collect();
        // Normal equations for rates ≈ b + A g.
        let n = g.len() as f64;
        let (sg, sgg) = (g.iter().sum::<f64>(), g.iter().map(|x| x * x).sum::<f64>());
        let (sr, sgr) = (rates.iter().sum::<f64>(), g.iter().zip(rates).map(|(a, b)| a * b).sum::<f64>());
        let det = n * sgg - sg * sg;
        if det.abs() > 1e-12 {
            let a = (n * sgr - sg * sr) / det;
            let b = (sr - a * sg) / n;
            let sse: f64 = g.iter().zip(rates).map(|(gi, ri)| (b + a * gi - ri).powi(2)).sum();
            if sse < best.0 {
                best = (sse, sigma, b, a);
            }
        }
        sigma += 0.1;
    }
    (best.1, best.2, best.3)
}

/// The shape of a profile aligned on a^x, beyond a fitted σ: how a flat-topped bump with compact
/// support differs from the Gaussian ²r.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileShape {
    /// Second-moment s.d. of the profile (deg): `√(Σ p Δ² / Σ p)`.
    pub sd_deg: f64,
    /// Fraction of the profile's mass more than 60° from a^x.
    pub mass_beyond_60: f64,
    /// The largest |Δ| (deg) where the profile is ≥ 5 % of its peak.
    pub half_width_5pct_deg: f64,
}

/// [`ProfileShape`] of `rates` at `offsets_deg`.
pub fn profile_shape(offsets_deg: &[f64], rates: &[f64]) -> ProfileShape {
    let total: f64 = rates.iter().sum();
    let peak = rates.iter().cloned().fold(0.0, f64::max);
    let pairs = || offsets_deg.iter().zip(rates);
    ProfileShape {
        sd_deg: (pairs().map(|(d, p)| p * d * d).sum::<f64>() / total).sqrt(),
        mass_beyond_60: pairs().filter(|(d, _)| d.abs() > 60.0).map(|(_, p)| p).sum::<f64>() / total,
        half_width_5pct_deg: pairs().filter(|(_, &p)| p >= 0.05 * peak).map(|(d, _)| d.abs()).fold(0.0, f64::max),
    }
}

/// One learning run: its trials, its final navigation map and its read-out tallies.
pub type LearningRun = (TrialSummary, NavigationMap, ReadoutTally);

/// Per trial of one run (V6): evaluations, those with an undefined greedy direction, and (spiking)
/// the summed fractions of cells at the baseline count and at floor or ceiling.
#[derive(Debug, Clone, Default)]
pub struct ReadoutTally {
    pub evaluations: Vec<f64>,
    pub undefined: Vec<f64>,
    pub at_baseline: Vec<f64>,
    pub floor_or_ceiling: Vec<f64>,
}

impl ReadoutTally {
    fn from_recorder(rec: &MemoryRecorder, trials: usize) -> Self {
        let mut t = Self {
            evaluations: vec![0.0; trials],
            undefined: vec![0.0; trials],
            at_baseline: vec![0.0; trials],
            floor_or_ceiling: vec![0.0; trials],
        };
        for (k, s) in rec.steps.iter().enumerate() {
            let i = s.trial as usize - 1;
            t.evaluations[i] += 1.0;
            t.undefined[i] += f64::from(u8::from(s.greedy_rad.is_nan()));
            // The rate model reports no spiking part: its read-out has no floor or baseline.
            if let Some(sp) = rec.spiking_steps.get(k) {
                t.at_baseline[i] += sp.readout_at_baseline;
                t.floor_or_ceiling[i] += sp.readout_at_floor_or_ceiling;
            }
        }
        t
    }
}

/// V6 per block of `block` trials over runs: (first trial, undefined fraction, at-baseline
/// fraction, floor-or-ceiling fraction), each the ratio of sums over the block's evaluations.
pub fn v6_blocks(runs: &[LearningRun], trials: usize, block: usize) -> Vec<(f64, f64, f64, f64)> {
    (0..trials.div_ceil(block))
        .map(|b| {
            let (mut n, mut u, mut z, mut e) = (0.0, 0.0, 0.0, 0.0);
            for (_, _, t) in runs {
                for i in b * block..((b + 1) * block).min(trials) {
                    n += t.evaluations[i];
                    u += t.undefined[i];
                    z += t.at_baseline[i];
                    e += t.floor_or_ceiling[i];
                }
            }
            let n = n.max(1.0);
            ((b * block + 1) as f64, u / n, z / n, e / n)
        })
        .collect()
}

/// V4/V5: both models learning over seeds, with maps after the trials of `plan.v5_trials`;
/// each run's final navigation map comes along. Replicate r of both models shares the streams
/// of (`plan.seed`, r): paired seeds.
pub fn v4_learning(cfg: &ModelConfig, plan: &ValidationPlan) -> Result<(Vec<LearningRun>, Vec<LearningRun>)> {
    let recording = RecordingOptions {
        map_trials: Some(plan.v5_trials.to_vec()),
        spike_trials: Some(Vec::new()),
        spike_all_trials: Some(false),
    };
    let models = [("rate", ModelKind::Rate, false), ("spiking", ModelKind::Spiking, false)];
    let stage = stage_plan(cfg, plan, &models, (plan.v4_seeds, plan.v4_trials, 0), recording)?;
    let trials = plan.v4_trials;
    let results = run_in_memory(&stage, jobs(), |run, mut out| {
        let map = out.recorder.maps.remove(&None).expect("run_trials records the final map");
        let tally = ReadoutTally::from_recorder(&out.recorder, trials);
        Ok((run.model == 1, (out.summary, map, tally)))
    })?;
    let (spiking, rate): (Vec<_>, Vec<_>) = results.into_iter().partition(|(s, _)| *s);
    Ok((rate.into_iter().map(|r| r.1).collect(), spiking.into_iter().map(|r| r.1).collect()))
}

/// Mean latency over runs and trials `lo..=hi` (1-based) divided by the mean optimal latency.
pub fn latency_ratio(runs: &[LearningRun], lo: usize, hi: usize) -> f64 {
    let (mut lat, mut opt) = (0.0, 0.0);
    for (r, _, _) in runs {
        for t in r.trials.iter().take(hi).skip(lo - 1) {
            lat += t.latency as f64;
            opt += t.optimal_latency as f64;
        }
    }
    lat / opt
}

/// Mean map error (deg) after `trial` over runs.
fn map_error_after(runs: &[LearningRun], trial: usize) -> f64 {
    mean(
        &runs
            .iter()
            .filter_map(|(r, _, _)| r.map_errors_deg.iter().find(|(k, _)| *k == trial).map(|x| x.1))
            .collect::<Vec<_>>(),
    )
}

/// Run V1–V5 on the spiking model `cfg` (its rate twin shares every shared section).
pub fn validate(
    cfg: &ModelConfig,
    plan: &ValidationPlan,
    mut progress: impl FnMut(&str),
) -> Result<(ValidationReport, ValidationSeries)> {
    let mut s = ValidationSeries::default();
    progress("V1 tags vs traces");
    (s.v1_corr, s.v1_trial) = v1_tags_vs_traces(cfg, plan)?;
    s.v5_after_trial = plan.v5_trials[1];
    progress("V2 read-out");
    s.v2_angle_deg = v2_readout(cfg, plan)?;
    progress("V3 bump");
    let (off, prof, cerr) = v3_bump(cfg, plan)?;
    let (sigma, _, _) = fit_gaussian(&off, &prof);
    s.v3_offset_deg = off;
    s.v3_rate_hz = prof;
    s.v3_centre_err_deg = cerr;
    progress("V4/V5 learning");
    let (rate, spiking) = v4_learning(cfg, plan)?;
    let t = plan.v4_trials;
    s.v4_shape = (rate.len(), t);
    s.v4_latency_rate = rate.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_latency_spiking = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.latency as f64)).collect();
    s.v4_optimal = spiking.iter().flat_map(|r| r.0.trials.iter().map(|x| x.optimal_latency as f64)).collect();
    let per_rate = figures::trials_to_criterion_per_run(&rate.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    let per_spiking = figures::trials_to_criterion_per_run(&spiking.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    let (ttc_rate, ttc_spiking) = (mean(&per_rate), mean(&per_spiking));
    // Paired by seed: run r of both models shares the run id, hence the start positions.
    s.v4_ttc_difference = per_spiking.iter().zip(&per_rate).map(|(a, b)| a - b).collect();
    let (diff, half) = crate::stats::mean_ci(&s.v4_ttc_difference);
    progress("V6 read-out flatness");
    let blocks_rate = v6_blocks(&rate, t, figures::CRITERION_WINDOW);
    let blocks_spiking = v6_blocks(&spiking, t, figures::CRITERION_WINDOW);
    s.v6_block_first_trial = blocks_rate.iter().map(|b| b.0).collect();
    s.v6_undefined_rate = blocks_rate.iter().map(|b| b.1).collect();
    s.v6_undefined_spiking = blocks_spiking.iter().map(|b| b.1).collect();
    s.v6_at_baseline = blocks_spiking.iter().map(|b| b.2).collect();
    s.v6_floor_or_ceiling = blocks_spiking.iter().map(|b| b.3).collect();
    let all = v6_blocks(&spiking, t, t)[0];
    let last = blocks_spiking.len() - 1;
    let [k1, k2] = plan.v5_trials;
    let report = ValidationReport::new(vec![
        Figure::at_least("v1_corr_mean", "V1 tag–trace correlation, mean", mean(&s.v1_corr), 0.9),
        Figure::at_least("v1_corr_p5", "V1 tag–trace correlation, 5th percentile", quantile(&s.v1_corr, 0.05), 0.85),
        // Two-sided: count noise must show (an analytic Σ w r in place of counts gives 0).
        Figure::within("v2_angle_mean_deg", "V2 read-out angle, mean (deg)", mean(&s.v2_angle_deg), 1.0, 10.0),
        Figure::at_most("v2_angle_p95_deg", "V2 read-out angle, 95th pct (deg)", quantile(&s.v2_angle_deg, 0.95), 30.0),
        Figure::within("v3_width_ratio", "V3 bump width / σ_AC", sigma / cfg.action_cells.sigma_ac_deg, 0.75, 1.25),
        Figure::at_most("v3_centre_err_deg", "V3 bump centre error, mean (deg)", mean(&s.v3_centre_err_deg), 5.0),
        Figure::at_most("v4_trials_to_criterion_rate", "V4 trials to criterion, rate", ttc_rate, 15.0),
        Figure::at_most("v4_trials_to_criterion_spiking", "V4 trials to criterion, spiking", ttc_spiking, 15.0),
        Figure::within(
            "v4_criterion_ratio",
            "V4 trials to criterion, spiking / rate",
            ttc_spiking / ttc_rate,
            0.5,
            1.5,
        ),
        Figure::within("v4_ttc_difference", "V4 trials to criterion, spiking − rate", diff, -5.0, 5.0),
        Figure::report("v4_ttc_difference_ci_lo", "V4 spiking − rate, 95 % interval, low", diff - half),
        Figure::report("v4_ttc_difference_ci_hi", "V4 spiking − rate, 95 % interval, high", diff + half),
        Figure::at_most(
            "v4_latency_ratio_rate",
            "V4 latency / optimal, trials 21-30, rate",
            latency_ratio(&rate, 21, 30),
            2.0,
        ),
        Figure::at_most(
            "v4_latency_ratio_spiking",
            "V4 latency / optimal, trials 21-30, spiking",
            latency_ratio(&spiking, 21, 30),
            2.0,
        ),
        Figure::report(
            &format!("v5_map_err_rate_deg_{k1}"),
            &format!("V5 map error after {k1}, rate (deg)"),
            map_error_after(&rate, k1),
        ),
        Figure::report(
            &format!("v5_map_err_spiking_deg_{k1}"),
            &format!("V5 map error after {k1}, spiking (deg)"),
            map_error_after(&spiking, k1),
        ),
        Figure::at_most(
            "v5_map_err_rate_deg",
            &format!("V5 map error after {k2}, rate (deg)"),
            map_error_after(&rate, k2),
            30.0,
        ),
        Figure::at_most(
            "v5_map_err_spiking_deg",
            &format!("V5 map error after {k2}, spiking (deg)"),
            map_error_after(&spiking, k2),
            30.0,
        ),
        Figure::report("v6_undefined_rate_first", "V6 undefined a^o, trials 1-5, rate", s.v6_undefined_rate[0]),
        Figure::at_most(
            "v6_undefined_spiking_first",
            "V6 undefined a^o, trials 1-5, spiking",
            s.v6_undefined_spiking[0],
            0.01,
        ),
        Figure::at_most(
            "v6_undefined_spiking_last",
            &format!("V6 undefined a^o, trials {}-{t}, spiking", s.v6_block_first_trial[last]),
            s.v6_undefined_spiking[last],
            0.01,
        ),
        Figure::report("v6_at_baseline", "V6 cells at exactly baseline count, spiking", all.2),
        Figure::at_most("v6_floor_or_ceiling", "V6 cells at floor or ceiling, spiking", all.3, 0.05),
    ]);
    s.v5_map_rate = rate.first().map(|r| r.1.clone());
    s.v5_map_spiking = spiking.first().map(|r| r.1.clone());
    Ok((report, s))
}
