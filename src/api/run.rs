//! Running one agent: recording declared up front ([`RunOptions`]), results back owned
//! ([`RunResult`]) or streamed into a run file ([`run_to_file`]), and existing run files read
//! back ([`read_run`]).

use super::datasets::{Dataset, Values};
use super::{Control, Model};
use crate::config::{ModelConfig, ModelKind, SynapseMonitorConfig};
use crate::record::schema::{self, steps, trials};
use crate::record::{RunFile, RunFileReader};
use crate::rng::RunId;
use crate::simulation::{build_agent, run_agent_until, Shadow};
use crate::task::record::{Population, Recorder, ShadowFinalRecord, StepRecord};
use crate::task::{Arena, MemoryRecorder, NavigationMap, TablesInMemory, TrialSummary, WeightsView};
use anyhow::{anyhow, bail, ensure, Result};
use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Which trials' spikes a spiking run records.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SpikeTrials {
    /// These trials (1-based).
    List(Vec<usize>),
    /// Every trial.
    All,
}

impl SpikeTrials {
    /// `1,10,50` or `all` (the command line's `--record-spikes`).
    pub fn parse(spec: &str) -> Result<Self> {
        if spec.trim() == "all" {
            return Ok(SpikeTrials::All);
        }
        let trials: Vec<usize> = spec
            .split(',')
            .map(|s| s.trim().parse::<usize>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow!("--record-spikes {spec}: expected trial numbers like 1,10,50 or `all`"))?;
        Ok(SpikeTrials::List(trials))
    }

    /// As the command line writes it: `1,10,50` or `all`.
    pub fn text(&self) -> String {
        match self {
            SpikeTrials::All => "all".into(),
            SpikeTrials::List(t) => t.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(","),
        }
    }
}

/// Synapse monitors from the command line's `--record-synapses SPEC` (`I:J` pairs, `strongest:K`,
/// `field`, comma-separated) and `--synapse-trials LIST|all`, added to the model's own
/// `[recording.synapses]` (`existing`).
pub fn parse_synapse_monitors(
    existing: Option<&SynapseMonitorConfig>,
    spec: &str,
    trials: Option<&str>,
) -> Result<SynapseMonitorConfig> {
    let bad = |item: &str| {
        anyhow!("--record-synapses {spec}: `{item}` is not I:J (action cell I, place cell J), strongest:K or field")
    };
    let mut m = existing.cloned().unwrap_or_default();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match item.split_once(':') {
            _ if item == "field" => m.tag_field = true,
            Some(("strongest", k)) => m.strongest = k.trim().parse().map_err(|_| bad(item))?,
            Some((i, j)) => {
                m.pairs.push([i.trim().parse().map_err(|_| bad(item))?, j.trim().parse().map_err(|_| bad(item))?])
            }
            None => return Err(bad(item)),
        }
    }
    match trials.map(str::trim) {
        None | Some("all") => {}
        Some(list) => {
            m.trials = list
                .split(',')
                .map(|s| s.trim().parse::<usize>())
                .collect::<Result<_, _>>()
                .map_err(|_| anyhow!("--synapse-trials {list}: expected trial numbers like 1,10 or `all`"))?;
        }
    }
    Ok(m)
}

/// One run, declared before it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Seed of the run's random streams.
    pub seed: u64,
    /// Replicate index: with the seed it names the run's streams (an experiment's run index).
    pub run_index: u64,
    pub trials: usize,
    /// Run the rate model alongside on the spiking agent's experience (spiking models only):
    /// tag–trace correlation, greedy-angle difference and both Q per step (`shadow/*`).
    pub shadow: bool,
    /// Trials whose spikes are recorded (spiking models); `None` keeps the model's
    /// `[recording]`.
    pub record_spikes: Option<SpikeTrials>,
    /// Synapse monitors (spiking models; `synapses/*`); `None` keeps the model's
    /// `[recording.synapses]`.
    pub record_synapses: Option<SynapseMonitorConfig>,
}

impl Default for RunOptions {
    /// Seed 1, replicate 0, 50 trials, no shadow, the model's own recording: `spikenav run`'s
    /// defaults.
    fn default() -> Self {
        Self { seed: 1, run_index: 0, trials: 50, shadow: false, record_spikes: None, record_synapses: None }
    }
}

/// Where a run is, for a progress callback. The callback is called before every simulated
/// step (so that a stop takes effect within one step) and after every trial: keep it cheap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    pub trials_done: usize,
    pub trials: usize,
}

/// The model of `model` with the recording of `opts`, checked before anything is allocated:
/// the model file a run file stores.
fn prepare(model: &Model, opts: &RunOptions) -> Result<ModelConfig> {
    let mut cfg = model.config().clone();
    if let Some(spec) = &opts.record_spikes {
        ensure!(
            cfg.has_spikes(),
            "--record-spikes {}: {} is a {} model, which has no spikes",
            spec.text(),
            model.name(),
            cfg.kind_name()
        );
    }
    match &opts.record_spikes {
        None => {}
        Some(SpikeTrials::All) => cfg.recording.spike_all_trials = true,
        Some(spec @ SpikeTrials::List(trials)) => {
            ensure!(trials.iter().all(|&k| k >= 1), "--record-spikes {}: trials count from 1", spec.text());
            if let Some(&k) = trials.iter().find(|&&k| k > opts.trials) {
                bail!(
                    "--record-spikes {}: trial {k} is out of range: allowed 1..={} (--trials)",
                    spec.text(),
                    opts.trials
                );
            }
            cfg.recording.spike_trials = trials.clone();
        }
    }
    if let Some(m) = &opts.record_synapses {
        cfg.recording.synapses = Some(m.clone());
        cfg.validate()?;
    }
    ensure!(opts.trials >= 1, "--trials {} is out of range: allowed ≥ 1", opts.trials);
    ensure!(
        !(opts.shadow && cfg.model.kind != ModelKind::Spiking),
        "--shadow runs the rate model alongside a spiking model; {} is a {} model",
        model.name(),
        cfg.kind_name()
    );
    crate::config::budget::check(&cfg, opts.trials, opts.shadow, 1).map_err(|e| match model.source() {
        Some(p) => e.in_file(p),
        None => e,
    })?;
    Ok(cfg)
}

/// Build the agent of `cfg` and run it into `rec`, asking `progress` before every step and
/// after every trial.
fn drive(
    cfg: &ModelConfig,
    opts: &RunOptions,
    rec: &mut dyn Recorder,
    progress: impl FnMut(Progress) -> Control,
) -> Result<TrialSummary> {
    let run_id = RunId::new(opts.seed, opts.run_index);
    let mut agent = build_agent(cfg, run_id, Shadow::from_flag(opts.shadow))?;
    let callback = RefCell::new(progress);
    let (done, stop) = (Cell::new(0), Cell::new(false));
    let ask = |k: usize| {
        done.set(k);
        let answer = (callback.borrow_mut())(Progress { trials_done: k, trials: opts.trials });
        stop.set(stop.get() || answer.is_stop());
    };
    run_agent_until(agent.as_mut(), cfg, run_id, opts.trials, rec, ask, || {
        ask(done.get());
        stop.get()
    })
}

/// Run one agent with everything recorded in memory (spikes too: mind `SpikeTrials::All` on
/// long spiking runs, or use [`run_to_file`], which streams them).
pub fn run(model: &Model, opts: &RunOptions, progress: impl FnMut(Progress) -> Control) -> Result<RunResult> {
    let cfg = prepare(model, opts)?;
    let mut rec = ResultRecorder::default();
    if cfg.has_spikes() {
        // As in the run file: both populations, empty when no trial's spikes were recorded.
        for pop in [Population::PlaceCells, Population::ActionCells] {
            rec.spikes.insert(pop, SpikeTrain::default());
        }
    }
    let summary = drive(&cfg, opts, &mut rec, progress)?;
    Ok(RunResult {
        model: cfg,
        seed: opts.seed,
        run_index: opts.run_index,
        summary,
        records: rec.memory,
        spikes: rec.spikes,
    })
}

/// Run one agent straight into the run file `path` (written as `path.tmp`, renamed when
/// complete; spikes streamed as they come, so memory does not grow with the run). On an error
/// (divergence, stop) no file gets the final name and the message says where the temporary
/// file with what was recorded is.
pub fn run_to_file(
    model: &Model,
    opts: &RunOptions,
    path: &Path,
    force: bool,
    progress: impl FnMut(Progress) -> Control,
) -> Result<(TrialSummary, PathBuf)> {
    let cfg = prepare(model, opts)?;
    // Refused before the file is created when even its least output cannot fit on the disk
    // (config::disk); warned when its worst case might not.
    if let Some(w) = crate::config::disk::check_run(&cfg, opts.trials, path, "--out")? {
        eprintln!("{w}");
    }
    let mut file = RunFile::create(path, &cfg, opts.seed, opts.run_index)?.replacing(force);
    match drive(&cfg, opts, &mut file, progress) {
        Ok(summary) => Ok((summary, file.finish()?)),
        Err(e) => {
            let tmp = file.abandon();
            Err(e.context(format!(
                "{}: no run file written; what was recorded is in {}",
                path.display(),
                tmp.display()
            )))
        }
    }
}

/// One population's spikes: times (ms, on the spike clock) and node ids, in time order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpikeTrain {
    pub timestamps_ms: Vec<f64>,
    pub node_ids: Vec<u64>,
}

/// A run, owned: what the run file holds, typed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The resolved model (with the run's recording), as the run file's `model` attribute.
    pub model: ModelConfig,
    pub seed: u64,
    pub run_index: u64,
    /// Per-trial table and map errors.
    pub summary: TrialSummary,
    /// Every record of the run but its spikes: steps, trials, the spiking and shadow columns,
    /// maps, final weights, synapse monitors.
    pub records: MemoryRecorder,
    /// Spikes per population (empty for a rate model or when no trial was recorded).
    pub spikes: BTreeMap<Population, SpikeTrain>,
}

impl RunResult {
    /// Steps to the goal per trial (`trials/latency`).
    pub fn latency(&self) -> Vec<u32> {
        self.records.trials.iter().map(|t| t.latency).collect()
    }

    /// (start, stop] of trial `trial` (1-based) on the spike clock: from its first evaluation
    /// to the end of its last theta cycle, plus the evaluation at s' that a censored trial's
    /// last step still runs. A brzosko2017 run: ((k − 1)·timeout, k·timeout], the original's
    /// run clock its spikes are on. `None` for a rate model or a trial without steps.
    pub fn trial_window_ms(&self, trial: usize) -> Option<(f64, f64)> {
        if let Some(b) = &self.model.brzosko {
            // The original's run clock: trial k spans ((k − 1)·timeout, k·timeout] ms.
            let t = b.task.timeout_ms as f64;
            return (1..=self.records.trials.len())
                .contains(&trial)
                .then(|| ((trial - 1) as f64 * t, trial as f64 * t));
        }
        let st = &self.records.spiking_steps;
        let rows: Vec<usize> = (0..self.records.steps.len().min(st.len()))
            .filter(|&i| self.records.steps[i].trial as usize == trial)
            .collect();
        let (first, last) = (*rows.first()?, *rows.last()?);
        let censored = self.records.trials.get(trial - 1).is_some_and(|t| t.censored);
        let extra = if censored { self.model.theta.evaluation_ms } else { 0.0 };
        Some((st[first].eval_start_ms, st[last].cycle_end_ms + extra))
    }

    /// The spikes of `population` in trial `trial` (1-based; every spike when `None`).
    pub fn spikes_of(&self, population: Population, trial: Option<usize>) -> SpikeTrain {
        let Some(all) = self.spikes.get(&population) else { return SpikeTrain::default() };
        let Some(t) = trial else { return all.clone() };
        let Some((a, b)) = self.trial_window_ms(t) else { return SpikeTrain::default() };
        // A spike is stamped at the end of its time step: the window is (a, b].
        let keep = all.timestamps_ms.iter().enumerate().filter(|(_, &x)| x > a && x <= b).map(|(i, _)| i);
        let (mut out, ids) = (SpikeTrain::default(), &all.node_ids);
        for i in keep {
            out.timestamps_ms.push(all.timestamps_ms[i]);
            out.node_ids.push(ids[i]);
        }
        out
    }

    /// Write the run file the command line writes for the same model, seed and options
    /// (temporary name, renamed when complete); an existing `path` is refused
    /// ([`Self::save_to`] with `force` replaces it).
    pub fn save(&self, path: &Path) -> Result<PathBuf> {
        self.save_to(path, false)
    }

    /// [`Self::save`] under the output rule ([`crate::api::check_output`]).
    pub fn save_to(&self, path: &Path, force: bool) -> Result<PathBuf> {
        crate::record::output::check_output(path, "path", force)?;
        let mut file = RunFile::create(path, &self.model, self.seed, self.run_index)?.replacing(force);
        replay(&self.records, &self.spikes, &mut file);
        file.finish()
    }

    /// Every dataset of the run file, named and shaped as there (spikes included), from
    /// memory.
    pub fn datasets(&self) -> Vec<Dataset> {
        let r = &self.records;
        let mut d = Vec::new();
        let tr = |name: &str| format!("{}/{name}", trials::GROUP);
        let t = &r.trials;
        d.push(Dataset::column(tr(trials::TRIAL), Values::U32(t.iter().map(|x| x.trial).collect())));
        d.push(Dataset::column(tr(trials::LATENCY), Values::U32(t.iter().map(|x| x.latency).collect())));
        d.push(Dataset::column(tr(trials::CENSORED), Values::Bool(t.iter().map(|x| x.censored).collect())));
        d.push(Dataset::pairs(tr(trials::START_CM), &t.iter().map(|x| x.start_cm).collect::<Vec<_>>(), Values::F64));
        let opt = t.iter().map(|x| x.optimal_latency).collect();
        d.push(Dataset::column(tr(trials::OPTIMAL_LATENCY), Values::U32(opt)));
        d.push(Dataset::column(tr(trials::WALL_HITS), Values::U32(t.iter().map(|x| x.wall_hits).collect())));
        let st = |name: &str| format!("{}/{name}", steps::GROUP);
        let s = &r.steps;
        d.push(Dataset::column(st(steps::TRIAL), Values::U32(s.iter().map(|x| x.trial).collect())));
        let pos: Vec<[f64; 2]> = s.iter().map(|x| x.position_cm).collect();
        d.push(Dataset::pairs(st(steps::POSITION_CM), &pos, Values::F64));
        let f =
            |name: &str, g: fn(&StepRecord) -> f64| Dataset::column(st(name), Values::F64(s.iter().map(g).collect()));
        d.push(f(steps::ACTION_RAD, |x| x.action_rad));
        d.push(f(steps::GREEDY_RAD, |x| x.greedy_rad));
        d.push(f(steps::EPSILON, |x| x.epsilon));
        d.push(f(steps::REWARD, |x| x.reward));
        d.push(f(steps::DELTA, |x| x.delta));
        columns(&mut d, &schema::SPIKING_STEP, &r.spiking_steps);
        columns(&mut d, &schema::SHADOW_STEP, &r.shadow_steps);
        columns(&mut d, &schema::DRIVEN_TRIAL, &r.driven_trials);
        columns(&mut d, &schema::DRIVEN_STEP, &r.driven_steps);
        for (&trial, map) in &r.maps {
            push_map(&mut d, &schema::map_group(trial), map);
        }
        if let Some(w) = &r.final_weights {
            d.push(Dataset::matrix(schema::WEIGHTS_FINAL, w.rows, w.cols, Values::F64(w.data.clone())));
        }
        if let Some(sh) = &r.shadow_final {
            let w = &sh.weights;
            d.push(Dataset::matrix(schema::SHADOW_WEIGHTS_FINAL, w.rows, w.cols, Values::F64(w.data.clone())));
            push_map(&mut d, schema::SHADOW_NAVIGATION_MAP, &sh.map);
        }
        for (&pop, train) in &self.spikes {
            let g = format!("{}/{}", schema::SPIKES, schema::population(pop));
            d.push(Dataset::column(format!("{g}/timestamps"), Values::F64(train.timestamps_ms.clone())));
            d.push(Dataset::column(format!("{g}/node_ids"), Values::U64(train.node_ids.clone())));
        }
        if let Some(m) = &r.synapses {
            let g = |name: &str| format!("{}/{name}", crate::record::synapses::GROUP);
            let (n, k) = (m.samples(), m.pairs.len());
            d.push(Dataset::pairs(g("pairs"), &m.pairs, Values::U64));
            d.push(Dataset::column(g("time_ms"), Values::F64(m.time_ms.clone())));
            d.push(Dataset::column(g("boundary"), Values::U8(m.boundary.clone())));
            d.push(Dataset::column(g("trial"), Values::U32(m.trial.clone())));
            d.push(Dataset::column(g("step"), Values::U64(m.step.clone())));
            d.push(Dataset::matrix(g("tag"), n, k, Values::F64(m.tag.clone())));
            d.push(Dataset::matrix(g("weight"), n, k, Values::F64(m.weight.clone())));
            if let Some(field) = &m.tag_field {
                d.push(Dataset::matrix(g("tag_field"), n, m.n_pc, Values::F64(field.clone())));
            }
        }
        d
    }
}

fn columns<R: Copy>(d: &mut Vec<Dataset>, cols: &[schema::Column<R>], records: &[R]) {
    if records.is_empty() {
        return;
    }
    for c in cols {
        d.push(Dataset::column(c.0, Values::F64(records.iter().map(|r| schema::get(c, r)).collect())));
    }
}

fn push_map(d: &mut Vec<Dataset>, group: &str, m: &NavigationMap) {
    d.push(Dataset::column(format!("{group}/{}", schema::map::X_CM), Values::F64(m.x_cm.clone())));
    d.push(Dataset::column(format!("{group}/{}", schema::map::Y_CM), Values::F64(m.y_cm.clone())));
    d.push(Dataset::column(format!("{group}/{}", schema::map::ANGLE_RAD), Values::F64(m.angle_rad.clone())));
}

/// Report a run held in memory to `rec` again (a run file being written), record by record.
fn replay(r: &MemoryRecorder, spikes: &BTreeMap<Population, SpikeTrain>, rec: &mut dyn Recorder) {
    if let Some(x) = &r.spiking_run {
        rec.spiking_run(x);
    }
    if let Some(x) = &r.calibration {
        rec.calibration(x);
    }
    r.steps.iter().for_each(|x| rec.step(x));
    r.trials.iter().for_each(|x| rec.trial(x));
    r.spiking_steps.iter().for_each(|x| rec.spiking_step(x));
    r.shadow_steps.iter().for_each(|x| rec.shadow_step(x));
    r.driven_trials.iter().for_each(|x| rec.driven_trial(x));
    r.driven_steps.iter().for_each(|x| rec.driven_step(x));
    for (&trial, map) in &r.maps {
        rec.navigation_map(trial, map);
    }
    let view =
        |m: &crate::task::memory::Matrix| WeightsView { n_ac: m.rows, n_pc: m.cols, data: Cow::Owned(m.data.clone()) };
    if let Some(w) = &r.final_weights {
        rec.final_weights(&view(w));
    }
    if let Some(s) = &r.shadow_final {
        rec.shadow_final(&ShadowFinalRecord { weights: view(&s.weights), map: s.map.clone() });
    }
    if let Some(s) = &r.synapses {
        rec.synapses(s);
    }
    for (&pop, train) in spikes {
        rec.spikes(pop, &train.timestamps_ms, &train.node_ids);
    }
}

/// Read an existing run file back into a [`RunResult`] (spikes included).
pub fn read_run(path: &Path) -> Result<RunResult> {
    let f = RunFileReader::open(path)?;
    let model = ModelConfig::from_toml_str(&f.model_text()?, &[]).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let records = f.read_all()?;
    let mut spikes = BTreeMap::new();
    for pop in [Population::PlaceCells, Population::ActionCells] {
        if let Some((timestamps_ms, node_ids)) = f.spikes(pop)? {
            spikes.insert(pop, SpikeTrain { timestamps_ms, node_ids });
        }
    }
    let arena = Arena::new(&model.task);
    let summary = TrialSummary {
        trials: records.trials.clone(),
        final_map_error_deg: records.final_map().map_or(f64::NAN, |m| m.error_deg(&arena)),
        map_errors_deg: records.maps.iter().filter_map(|(k, m)| Some(((*k)?, m.error_deg(&arena)))).collect(),
        diverged: None,
        stopped_in_trial: None,
    };
    Ok(RunResult { model, seed: f.seed()?, run_index: f.run_index()?, summary, records, spikes })
}

/// What [`run`] records: the in-memory tables and the spikes.
#[derive(Default)]
struct ResultRecorder {
    memory: MemoryRecorder,
    spikes: BTreeMap<Population, SpikeTrain>,
}

impl TablesInMemory for ResultRecorder {
    fn tables(&mut self) -> &mut MemoryRecorder {
        &mut self.memory
    }
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]) {
        let train = self.spikes.entry(population).or_default();
        train.timestamps_ms.extend_from_slice(times_ms);
        train.node_ids.extend_from_slice(node_ids);
    }
}
