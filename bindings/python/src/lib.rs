//! `spikenav._native`: the Python bindings, a thin layer over [`spikenav::api`] and nothing
//! else (no model internals). The pure-Python package `spikenav` (python/spikenav) wraps these
//! functions with docstrings, pandas/Neo conversions and a progress display.
//!
//! Rust runs with the GIL released; every long call polls Python's signal handlers from its
//! progress callback (at most every [`POLL`]), so Ctrl-C stops it before its next step and
//! raises `KeyboardInterrupt`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spikenav::api::{self, Control, Dataset, ExperimentOptions, Model, Population, RunOptions, SpikeTrials, Values};
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a running call looks at Python's signals and progress callback.
const POLL: Duration = Duration::from_millis(100);

create_exception!(_native, ModelError, PyValueError, "A model, experiment or protocol was refused.");

/// A Rust error as a Python exception: `ModelError` (with `.field`, `.value`, `.allowed`) for a
/// refused parameter, `RuntimeError` for everything else; the message is the command line's.
fn to_py(e: anyhow::Error) -> PyErr {
    let msg = format!("{e:#}");
    match e.chain().find_map(|c| c.downcast_ref::<api::ModelError>()) {
        Some(me) => Python::attach(|py| {
            let err = ModelError::new_err(msg);
            let v = err.value(py);
            let _ = v.setattr("field", me.field());
            let _ = v.setattr("value", me.value());
            let _ = v.setattr("allowed", me.allowed());
            err
        }),
        None => PyRuntimeError::new_err(msg),
    }
}

/// Polls Python (signals, the user's progress callable) at most every [`POLL`] from inside a
/// call that runs without the GIL; keeps the first Python error to re-raise afterwards.
struct Poller {
    last: Mutex<Instant>,
    error: Mutex<Option<PyErr>>,
    callback: Option<Py<PyAny>>,
}

impl Poller {
    fn new(callback: Option<Py<PyAny>>) -> Self {
        Self { last: Mutex::new(Instant::now()), error: Mutex::new(None), callback }
    }

    /// `force` at the end of a trial or run, so the display catches up.
    fn poll(&self, done: usize, total: usize, force: bool) -> Control {
        if self.error.lock().expect("poller").is_some() {
            return Control::Stop;
        }
        {
            let mut last = self.last.lock().expect("poller");
            if !force && last.elapsed() < POLL {
                return Control::Continue;
            }
            *last = Instant::now();
        }
        let r = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = &self.callback {
                cb.call1(py, (done, total))?;
            }
            Ok(())
        });
        match r {
            Ok(()) => Control::Continue,
            Err(e) => {
                *self.error.lock().expect("poller") = Some(e);
                Control::Stop
            }
        }
    }

    /// The Python error that stopped the call, else the Rust one.
    fn finish<T>(self, r: anyhow::Result<T>) -> PyResult<T> {
        match (r, self.error.into_inner().expect("poller")) {
            (Ok(x), _) => Ok(x),
            (Err(_), Some(py_err)) => Err(py_err),
            (Err(e), None) => Err(to_py(e)),
        }
    }
}

/// A validated model (`spikenav.load_model`).
#[pyclass(module = "spikenav._native", name = "Model", frozen)]
struct PyModel(Model);

#[pymethods]
impl PyModel {
    /// "rate" or "spiking".
    #[getter]
    fn kind(&self) -> &'static str {
        self.0.kind()
    }

    /// The resolved model as TOML (what a run file stores in its `model` attribute).
    fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    fn __repr__(&self) -> String {
        let src = self.0.source().map_or_else(String::new, |p| format!(" from {}", p.display()));
        format!("<spikenav model: {}{src}>", self.0.kind())
    }
}

#[pyfunction]
#[pyo3(signature = (path, overrides))]
fn load_model(path: PathBuf, overrides: Vec<String>) -> PyResult<PyModel> {
    Model::load(&path, &overrides).map(PyModel).map_err(|e| to_py(e.into()))
}

/// One run, owned (`spikenav.run`, `spikenav.read_run`).
#[pyclass(module = "spikenav._native", name = "RunResult", frozen)]
struct PyRun(api::RunResult);

fn array<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, v);
    Ok(if shape.len() == 1 { a.into_any() } else { a.reshape(shape.to_vec())?.into_any() })
}

fn dataset_array<'py>(py: Python<'py>, d: &Dataset) -> PyResult<Bound<'py, PyAny>> {
    match &d.values {
        Values::F64(v) => array(py, v.clone(), &d.shape),
        Values::U64(v) => array(py, v.clone(), &d.shape),
        Values::U32(v) => array(py, v.clone(), &d.shape),
        Values::U8(v) => array(py, v.clone(), &d.shape),
        Values::Bool(v) => array(py, v.clone(), &d.shape),
    }
}

fn population(name: &str) -> PyResult<Population> {
    match name {
        "place_cells" => Ok(Population::PlaceCells),
        "action_cells" => Ok(Population::ActionCells),
        _ => Err(PyValueError::new_err(format!("population {name:?}: allowed \"place_cells\" or \"action_cells\""))),
    }
}

#[pymethods]
impl PyRun {
    /// Every dataset of the run file as {path: numpy array}, e.g. "trials/latency".
    fn datasets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for d in self.0.datasets() {
            out.set_item(&d.path, dataset_array(py, &d)?)?;
        }
        Ok(out)
    }

    /// The run file's root attributes: seed, run_index, model (TOML) and, for the spiking
    /// model, its derived constants.
    fn attrs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.0;
        let out = PyDict::new(py);
        out.set_item("seed", r.seed)?;
        out.set_item("run_index", r.run_index)?;
        out.set_item("model", r.model.to_toml_string())?;
        out.set_item("kind", r.model.kind_name())?;
        if let Some(s) = &r.records.spiking_run {
            out.set_item("baseline_drive_mv", s.baseline_drive_mv)?;
            out.set_item("eta_s", s.eta_s)?;
            out.set_item("kappa", s.kappa)?;
            out.set_item("psp_mv_per_weight", s.psp_mv_per_weight)?;
            out.set_item("readout_gain_hz_per_q", s.readout_gain_hz_per_q)?;
            out.set_item("readout_mv_per_q", s.readout_mv_per_q)?;
        }
        out.set_item("final_map_error_deg", r.summary.final_map_error_deg)?;
        Ok(out)
    }

    /// (times ms, node ids) of a population, within trial `trial`'s window when given.
    #[pyo3(signature = (population_name, trial=None))]
    fn spikes<'py>(
        &self,
        py: Python<'py>,
        population_name: &str,
        trial: Option<usize>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let s = self.0.spikes_of(population(population_name)?, trial);
        let n = s.timestamps_ms.len();
        Ok((array(py, s.timestamps_ms, &[n])?, array(py, s.node_ids, &[n])?))
    }

    /// (start, stop] of trial `trial` on the spike clock (ms), or None.
    fn trial_window_ms(&self, trial: usize) -> Option<(f64, f64)> {
        (trial >= 1).then(|| self.0.trial_window_ms(trial)).flatten()
    }

    /// Write the run file the command line writes for the same run.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<String> {
        let r = &self.0;
        py.detach(|| r.save(&path)).map(|p| p.display().to_string()).map_err(to_py)
    }
}

/// `[1, 10]`, `"1,10"` or `"all"`.
fn spike_trials(spec: Option<&Bound<'_, PyAny>>) -> PyResult<Option<SpikeTrials>> {
    let Some(spec) = spec else { return Ok(None) };
    if let Ok(s) = spec.extract::<String>() {
        return SpikeTrials::parse(&s).map(Some).map_err(to_py);
    }
    let trials: Vec<usize> = spec
        .extract()
        .map_err(|_| PyValueError::new_err("record_spikes: expected a list of trial numbers (from 1) or \"all\""))?;
    Ok(Some(SpikeTrials::List(trials)))
}

#[pyfunction]
#[pyo3(signature = (model, seed, run_index, trials, shadow, record_spikes, record_synapses, synapse_trials, progress))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    model: &PyModel,
    seed: u64,
    run_index: u64,
    trials: usize,
    shadow: bool,
    record_spikes: Option<&Bound<'_, PyAny>>,
    record_synapses: Option<String>,
    synapse_trials: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyRun> {
    let model = &model.0;
    let record_synapses = record_synapses
        .map(|spec| {
            api::run::parse_synapse_monitors(
                model.config().recording.synapses.as_ref(),
                &spec,
                synapse_trials.as_deref(),
            )
        })
        .transpose()
        .map_err(to_py)?;
    let opts =
        RunOptions { seed, run_index, trials, shadow, record_spikes: spike_trials(record_spikes)?, record_synapses };
    let poller = Poller::new(progress);
    let mut shown = usize::MAX;
    let r = py.detach(|| {
        api::run(model, &opts, |p| {
            let force = p.trials_done != std::mem::replace(&mut shown, p.trials_done);
            poller.poll(p.trials_done, p.trials, force)
        })
    });
    poller.finish(r).map(PyRun)
}

#[pyfunction]
fn read_run(py: Python<'_>, path: PathBuf) -> PyResult<PyRun> {
    py.detach(|| api::read_run(&path)).map(PyRun).map_err(to_py)
}

#[pyfunction]
#[pyo3(signature = (path, out, jobs, resume, seeds, trials, models, axes, progress))]
#[allow(clippy::too_many_arguments)]
fn experiment<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    jobs: usize,
    resume: bool,
    seeds: Option<usize>,
    trials: Option<usize>,
    models: Vec<String>,
    axes: Vec<(String, Vec<String>)>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let axes = axes
        .iter()
        .map(|(key, values)| api::axis(key, &values.iter().map(String::as_str).collect::<Vec<_>>()))
        .collect::<Result<_, _>>()
        .map_err(|e| to_py(e.into()))?;
    let opts = ExperimentOptions { resume, seeds, trials, models, axes, ..ExperimentOptions::new(out, jobs) };
    let poller = Poller::new(progress);
    let r = py
        .detach(|| api::experiment(&path, &opts, |p| poller.poll(p.trials_done, p.trials, p.trials_done == p.trials)));
    let outcome = poller.finish(r)?;
    let d = PyDict::new(py);
    d.set_item("name", &outcome.plan.experiment.file.name)?;
    d.set_item("runs", outcome.report.ran)?;
    d.set_item("skipped", outcome.report.skipped)?;
    d.set_item("wall_s", outcome.report.wall_s)?;
    if let Some(s) = &outcome.summary {
        d.set_item("summary_path", s.path.display().to_string())?;
        d.set_item("table", &s.table)?;
    }
    Ok(d)
}

#[pyfunction]
#[pyo3(signature = (path, overrides, out))]
fn protocol<'py>(
    py: Python<'py>,
    path: PathBuf,
    overrides: Vec<String>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = py.detach(|| api::protocol(&path, &overrides)).map_err(to_py)?;
    if let Some(out) = &out {
        py.detach(|| r.save(out)).map_err(to_py)?;
    }
    let d = PyDict::new(py);
    d.set_item("name", &r.protocol.name)?;
    if let Some((key, values)) = &r.sweep {
        d.set_item("sweep_key", key)?;
        d.set_item("sweep_values", array(py, values.clone(), &[values.len()])?)?;
    }
    let variants = PyList::empty(py);
    for v in &r.variants {
        let vd = PyDict::new(py);
        vd.set_item("name", &v.name)?;
        let traces = PyList::empty(py);
        for t in &v.traces {
            let td = PyDict::new(py);
            for (name, col) in
                [("time_ms", &t.time_ms), ("x", &t.x), ("y", &t.y), ("e", &t.e), ("c", &t.c), ("d", &t.d), ("w", &t.w)]
            {
                td.set_item(name, array(py, col.clone(), &[col.len()])?)?;
            }
            td.set_item("delta_w", array(py, t.delta_w.clone(), &[t.delta_w.len()])?)?;
            traces.append(td)?;
        }
        vd.set_item("traces", traces)?;
        variants.append(vd)?;
    }
    d.set_item("variants", variants)?;
    Ok(d)
}

#[pyfunction]
#[pyo3(signature = (model, overrides, quick, out, stage))]
fn validate<'py>(
    py: Python<'py>,
    model: PathBuf,
    overrides: Vec<String>,
    quick: bool,
    out: Option<PathBuf>,
    stage: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let r = py.detach(|| {
        api::validate(&model, &overrides, quick, threads, |s| {
            if let Some(cb) = &stage {
                Python::attach(|py| {
                    let _ = cb.call1(py, (s,));
                });
            }
        })
    });
    let outcome = r.map_err(to_py)?;
    if let Some(out) = &out {
        py.detach(|| outcome.save(out)).map_err(to_py)?;
    }
    let d = PyDict::new(py);
    d.set_item("passed", outcome.passed())?;
    d.set_item("table", outcome.report.table())?;
    let figures = PyList::empty(py);
    for f in &outcome.report.figures {
        let fd = PyDict::new(py);
        fd.set_item("key", &f.key)?;
        fd.set_item("label", &f.label)?;
        fd.set_item("value", f.value)?;
        fd.set_item("tolerance", format!("{:?}", f.tolerance))?;
        fd.set_item("passes", f.passes())?;
        figures.append(fd)?;
    }
    d.set_item("figures", figures)?;
    Ok(d)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyRun>()?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(read_run, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(protocol, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    Ok(())
}
