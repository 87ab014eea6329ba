//! `spikenav._native`: the Python bindings, a thin layer over [`spikenav::api`] and nothing
//! else (no model internals). The pure-Python package `spikenav` (python/spikenav) wraps these
//! functions with argument checks in Python's terms, docstrings, pandas/Neo conversions and a
//! progress display.
//!
//! Every long call runs on a worker thread while the calling thread, the one that holds the
//! GIL, waits in slices of [`POLL`]: between slices it checks Python's signals (only the main
//! thread sees them, so polling from a worker or a rayon thread loses Ctrl-C) and calls the
//! progress callable. Ctrl-C sets a stop flag the library's progress callbacks answer
//! ([`Control::Stop`]): a run stops before its next step, an experiment's runs in flight stop
//! and keep their `.tmp` files (resumable). `validate` and `protocol` have no stop hook in the
//! library: the call returns `KeyboardInterrupt` at once, and the computation left behind on its
//! worker thread ends on its own, writing nothing (its `out` is written here, after it).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyFileExistsError, PyFileNotFoundError, PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spikenav::api::{self, Control, Dataset, ExperimentOptions, Model, Population, RunOptions, SpikeTrials, Values};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// How often the calling thread looks at Python's signals and calls the progress callable.
const POLL: Duration = Duration::from_millis(100);

create_exception!(_native, ModelError, PyValueError, "A model, experiment or protocol was refused.");

/// A Rust error as a Python exception: `ModelError` (with `.field`, `.value`, `.allowed`) for a
/// refused parameter, `FileNotFoundError` for a missing file, `KeyboardInterrupt` for a stopped
/// call, `RuntimeError` for everything else; the message is the command line's (the Python
/// layer rewrites its `--flags` into argument names).
fn to_py(e: anyhow::Error) -> PyErr {
    let msg = format!("{e:#}");
    if let Some(me) = e.chain().find_map(|c| c.downcast_ref::<api::ModelError>()) {
        return Python::attach(|py| {
            let err = ModelError::new_err(msg);
            let v = err.value(py);
            let _ = v.setattr("field", me.field());
            let _ = v.setattr("value", me.value());
            let _ = v.setattr("allowed", me.allowed());
            err
        });
    }
    if e.chain().any(|c| c.downcast_ref::<api::Stopped>().is_some()) {
        return PyKeyboardInterrupt::new_err(msg);
    }
    // An output that exists (up front) or appeared while it was written: `force=True` replaces.
    if e.chain()
        .any(|c| c.downcast_ref::<api::OutputExists>().is_some() || c.downcast_ref::<api::NameTaken>().is_some())
    {
        return PyFileExistsError::new_err(msg);
    }
    let not_found = e
        .chain()
        .filter_map(|c| c.downcast_ref::<std::io::Error>())
        .any(|io| io.kind() == std::io::ErrorKind::NotFound);
    if not_found {
        return PyFileNotFoundError::new_err(msg);
    }
    PyRuntimeError::new_err(msg)
}

/// What a worker thread shares with the thread that waits for it.
#[derive(Default)]
struct Shared {
    /// Set by the waiting thread on Ctrl-C (or an error of the progress callable).
    stop: AtomicBool,
    done: AtomicUsize,
    total: AtomicUsize,
    /// Counts the stages of an experiment (a tuned one has two: selection, report).
    stage: AtomicUsize,
    /// (done, total) last seen, to tell a new stage from the progress of the current one.
    last: Mutex<(usize, usize)>,
    /// Stage names (validate) not yet shown.
    messages: Mutex<Vec<String>>,
}

impl Shared {
    /// Record progress (from any worker thread) and answer whether to go on. A new total, or
    /// a count back at zero, starts a new stage.
    fn report(&self, done: usize, total: usize) -> Control {
        {
            let mut last = self.last.lock().expect("progress");
            let (last_done, last_total) = *last;
            if last_total != 0 && (total != last_total || done == 0 && last_done > 0) {
                self.stage.fetch_add(1, Ordering::Relaxed);
            }
            *last = (done, total);
            self.total.store(total, Ordering::Relaxed);
            self.done.store(done, Ordering::Relaxed);
        }
        if self.stop.load(Ordering::Relaxed) {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// How a call answers Ctrl-C: wait for the worker to stop (it answers the stop flag within a
/// step, so its files are left consistent and its locks released), or return at once.
#[derive(Clone, Copy, PartialEq)]
enum OnStop {
    Wait,
    Abandon,
}

/// Run `work` on a worker thread; wait on the calling thread in slices of [`POLL`], checking
/// signals and calling `tick` (with the GIL: it may call Python) between slices and at the end.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    on_stop: OnStop,
    mut tick: impl FnMut(&Shared) -> PyResult<()>,
    work: impl FnOnce(Arc<Shared>) -> anyhow::Result<T> + Send + 'static,
) -> PyResult<T> {
    let shared = Arc::new(Shared::default());
    let (tx, rx) = mpsc::channel();
    let worker = Arc::clone(&shared);
    std::thread::Builder::new()
        .name("spikenav-call".into())
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(worker)));
            let _ = tx.send(r.unwrap_or_else(|p| {
                let what = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                Err(anyhow::anyhow!("internal error (a panic in spikenav): {what}"))
            }));
        })
        .map_err(|e| PyRuntimeError::new_err(format!("could not start a worker thread: {e}")))?;
    // Only this thread receives; the mutex makes the receiver shareable with `detach`.
    let rx = Mutex::new(rx);
    let recv = |timeout: Option<Duration>| {
        let rx = rx.lock().expect("receiver");
        match timeout {
            Some(t) => rx.recv_timeout(t),
            None => rx.recv().map_err(|_| mpsc::RecvTimeoutError::Disconnected),
        }
    };
    loop {
        match py.detach(|| recv(Some(POLL))) {
            Ok(r) => {
                // A signal that came in the last slice still counts: the call was interrupted.
                py.check_signals()?;
                if r.is_ok() {
                    tick(&shared)?;
                }
                return r.map_err(to_py);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals().and_then(|()| tick(&shared)) {
                    shared.stop.store(true, Ordering::Relaxed);
                    if on_stop == OnStop::Wait {
                        let _ = py.detach(|| recv(None));
                    }
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("internal error: the worker thread ended without a result"))
            }
        }
    }
}

/// A tick that calls the Python progress callable `cb(stage, done, total)` when it changed.
fn progress_tick<'a, 'py>(cb: Option<&'a Bound<'py, PyAny>>) -> impl FnMut(&Shared) -> PyResult<()> + 'a {
    let mut last = None;
    move |sh: &Shared| {
        let Some(cb) = cb else { return Ok(()) };
        let now = (sh.stage.load(Ordering::Relaxed), sh.done.load(Ordering::Relaxed), sh.total.load(Ordering::Relaxed));
        if now.2 > 0 && last != Some(now) {
            last = Some(now);
            cb.call1(now)?;
        }
        Ok(())
    }
}

/// A tick that does nothing (signals are still checked).
fn no_tick(_: &Shared) -> PyResult<()> {
    Ok(())
}

/// A validated model (`spikenav.load_model`; the Python class `spikenav.Model` wraps it).
#[pyclass(module = "spikenav._native", name = "Model", frozen)]
struct PyModel(Model);

#[pymethods]
impl PyModel {
    /// "rate" or "spiking".
    #[getter]
    fn kind(&self) -> &'static str {
        self.0.kind()
    }

    /// The file the model was loaded from, or None (a model from TOML text).
    #[getter]
    fn source(&self) -> Option<String> {
        self.0.source().map(|p| p.display().to_string())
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
fn load_model(py: Python<'_>, path: PathBuf, overrides: Vec<String>) -> PyResult<PyModel> {
    py.detach(|| Model::load(&path, &overrides)).map(PyModel).map_err(|e| to_py(e.into()))
}

/// A model from TOML text (a run file's `model` attribute), with overrides.
#[pyfunction]
#[pyo3(signature = (text, overrides))]
fn model_from_toml(text: &str, overrides: Vec<String>) -> PyResult<PyModel> {
    Model::from_toml(text, &overrides).map(PyModel).map_err(|e| to_py(e.into()))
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
        _ => Err(PyValueError::new_err(format!(
            "population={:?}: allowed \"place_cells\" or \"action_cells\"",
            short(name)
        ))),
    }
}

/// At most 80 characters of a user's input in an error message.
fn short(s: &str) -> String {
    const MAX: usize = 80;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        format!("{}… ({} characters)", s.chars().take(MAX).collect::<String>(), s.chars().count())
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

    /// Write the run file the command line writes for the same run; an existing `path` only
    /// with `force`.
    #[pyo3(signature = (path, force))]
    fn save(&self, py: Python<'_>, path: PathBuf, force: bool) -> PyResult<String> {
        let r = &self.0;
        py.detach(|| r.save_to(&path, force)).map(|p| p.display().to_string()).map_err(to_py)
    }
}

/// `[1, 10]`, `"1,10"` or `"all"`.
fn spike_trials(spec: Option<&Bound<'_, PyAny>>) -> PyResult<Option<SpikeTrials>> {
    let Some(spec) = spec else { return Ok(None) };
    if let Ok(s) = spec.extract::<String>() {
        return SpikeTrials::parse(&s).map(Some).map_err(|e| PyValueError::new_err(format!("{e:#}")));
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
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRun> {
    let model = model.0.clone();
    let record_synapses = record_synapses
        .map(|spec| {
            api::run::parse_synapse_monitors(
                model.config().recording.synapses.as_ref(),
                &spec,
                synapse_trials.as_deref(),
            )
        })
        .transpose()
        .map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    let opts =
        RunOptions { seed, run_index, trials, shadow, record_spikes: spike_trials(record_spikes)?, record_synapses };
    interruptible(py, OnStop::Wait, progress_tick(progress), move |sh| {
        api::run(&model, &opts, |p| sh.report(p.trials_done, p.trials))
    })
    .map(PyRun)
}

#[pyfunction]
fn read_run(py: Python<'_>, path: PathBuf) -> PyResult<PyRun> {
    interruptible(py, OnStop::Wait, no_tick, move |_| api::read_run(&path)).map(PyRun)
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
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let axes = axes
        .iter()
        .map(|(key, values)| api::axis(key, &values.iter().map(String::as_str).collect::<Vec<_>>()))
        .collect::<Result<_, _>>()
        .map_err(|e| to_py(e.into()))?;
    let opts = ExperimentOptions { resume, seeds, trials, models, axes, ..ExperimentOptions::new(out, jobs) };
    let outcome = interruptible(py, OnStop::Wait, progress_tick(progress), move |sh| {
        api::experiment(&path, &opts, |p| sh.report(p.trials_done, p.trials))
    })?;
    let d = PyDict::new(py);
    d.set_item("name", &outcome.plan.experiment.file.name)?;
    d.set_item("runs", outcome.report.ran)?;
    d.set_item("skipped", outcome.report.skipped)?;
    d.set_item("wall_s", outcome.report.wall_s)?;
    if let Some(s) = &outcome.summary {
        d.set_item("summary_path", s.path.display().to_string())?;
        d.set_item("table", &s.table)?;
    }
    if let Some(t) = &outcome.tuning {
        d.set_item("selection_dir", t.dir.display().to_string())?;
        d.set_item("selection_table", t.table.as_deref())?;
    }
    Ok(d)
}

#[pyfunction]
#[pyo3(signature = (path, overrides, out, force))]
fn protocol<'py>(
    py: Python<'py>,
    path: PathBuf,
    overrides: Vec<String>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    // The output rule before any work, as on the command line.
    if let Some(out) = &out {
        api::check_output(out, "out", force).map_err(to_py)?;
    }
    let r = interruptible(py, OnStop::Abandon, no_tick, move |_| api::protocol(&path, &overrides))?;
    if let Some(out) = out {
        let r = r.clone();
        interruptible(py, OnStop::Wait, no_tick, move |_| r.save_to(&out, force))?;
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
#[pyo3(signature = (model, overrides, quick, out, force, stage))]
#[allow(clippy::too_many_arguments)]
fn validate<'py>(
    py: Python<'py>,
    model: PathBuf,
    overrides: Vec<String>,
    quick: bool,
    out: Option<PathBuf>,
    force: bool,
    stage: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    // The output rule before the 25–70 s of work, as on the command line.
    if let Some(out) = &out {
        api::check_output(out, "out", force).map_err(to_py)?;
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    // The stage names go from the worker to the waiting thread, which hands them to `stage`.
    let tell = |sh: &Shared| -> PyResult<()> {
        let new = std::mem::take(&mut *sh.messages.lock().expect("stages"));
        if let Some(cb) = stage {
            for s in new {
                cb.call1((s,))?;
            }
        }
        Ok(())
    };
    let outcome = interruptible(py, OnStop::Abandon, tell, move |sh| {
        api::validate(&model, &overrides, quick, threads, |s| sh.messages.lock().expect("stages").push(s.to_string()))
    })?;
    if let Some(out) = out {
        let o = outcome.clone();
        interruptible(py, OnStop::Wait, no_tick, move |_| o.save_to(&out, force))?;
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

/// The command line `spikenav ARGS…` (the `spikenav` command the wheel installs): `argv` as
/// the process would get it, `argv[0]` the program name. Returns the exit code.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> i32 {
    py.detach(|| match spikenav::cli::main_from(argv) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e:#}");
            2
        }
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // Load numpy's C API now (a fallible import, then the cached capsule): fetched lazily by
    // the first array of a call, a pending Ctrl-C made its import fail and `numpy` panic
    // ("Failed to access NumPy array API capsule") instead of raising KeyboardInterrupt.
    py.import("numpy")?;
    let _ = PyArray1::<f64>::zeros(py, 0, false);
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyRun>()?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    m.add_function(wrap_pyfunction!(model_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(read_run, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(protocol, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    Ok(())
}
