//! The run file (SPEC §6). Its names are a contract that `analysis/`, experiment summaries and
//! users' own scripts rely on:
//!
//! - root attributes `spikenav_version`, `model` (resolved TOML), `seed`, `run_index`, and the
//!   SONATA `magic` / `version`;
//! - `/task` attributes `arena_cm`, `goal_x_cm`, `goal_y_cm`, `goal_radius_cm`, `step_cm`;
//! - `/trials/{latency, censored, start_cm (n×2), optimal_latency, wall_hits}`;
//! - `/steps/{trial, position_cm (n×2), action_rad, greedy_rad, epsilon, reward, delta}` and
//!   any per-step series a model reports (e.g. `/steps/eval_start_ms`, `/shadow/...`);
//! - `/weights/final` (N_AC × N_PC) and other matrices;
//! - `/navigation_map/{x_cm, y_cm, angle_rad}` and `/navigation_map/trial_K/...`;
//! - `/spikes/{place_cells, action_cells}` in the SONATA layout ([`super::sonata`]);
//! - `/synapses/*` when the run has synapse monitors ([`super::synapses`]).
//!
//! The file is written as `NAME.tmp` and renamed to `NAME` only when complete, so a file with
//! the final name is always a finished run.

use super::sonata::{SpikeWriter, SONATA_MAGIC, SONATA_VERSION};
use super::{Population, Recorder, StepRecord, SynapseRecord, TrialRecord};
use crate::config::ModelConfig;
use crate::task::NavigationMap;
use anyhow::{anyhow, Context, Result};
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group, Location};
use ndarray::Array2;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The temporary name a run file has while it is being written.
pub fn temp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Reopen a file just written and read its trial table: HDF5 refuses a file shorter than its
/// superblock says (a write lost to a full disk or a file-size limit), so a file that passes is
/// whole. Called before a run file is given its final name.
pub fn verify_readable(path: &Path) -> Result<()> {
    let check = || -> hdf5::Result<()> {
        let f = File::open(path)?;
        if f.link_exists("trials") {
            f.dataset("trials/latency")?.read_raw::<u32>()?;
        }
        Ok(())
    };
    check().with_context(|| {
        format!(
            "{} does not read back after writing (disk full or a file-size limit?); it keeps its temporary name",
            path.display()
        )
    })
}

/// Write a string attribute.
pub fn write_str_attr(loc: &Location, name: &str, value: &str) -> Result<()> {
    let v: VarLenUnicode = value.parse().map_err(|e| anyhow!("attribute {name}: {e:?}"))?;
    loc.new_attr::<VarLenUnicode>().shape(()).create(name)?.write_scalar(&v)?;
    Ok(())
}

/// Write a scalar attribute.
pub fn write_attr<T: hdf5::H5Type>(loc: &Location, name: &str, value: T) -> Result<()> {
    loc.new_attr::<T>().shape(()).create(name)?.write_scalar(&value)?;
    Ok(())
}

/// The `/task` attributes every file with results carries: arena, goal and step (SPEC §6).
pub fn write_task_attrs(task: &Group, t: &crate::config::TaskConfig) -> Result<()> {
    for (name, v) in [
        ("arena_cm", t.arena_cm),
        ("goal_x_cm", t.goal_x_cm),
        ("goal_y_cm", t.goal_y_cm),
        ("goal_radius_cm", t.goal_radius_cm),
        ("step_cm", t.step_cm),
    ] {
        write_attr(task, name, v)?;
    }
    Ok(())
}

/// Write a 1-D dataset.
pub fn write_vec<T: hdf5::H5Type>(g: &Group, name: &str, data: &[T]) -> Result<()> {
    g.new_dataset_builder().with_data(data).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Write an n×2 dataset from pairs.
pub fn write_pairs(g: &Group, name: &str, data: &[[f64; 2]]) -> Result<()> {
    let flat: Vec<f64> = data.iter().flat_map(|p| [p[0], p[1]]).collect();
    let arr = Array2::from_shape_vec((data.len(), 2), flat)?;
    g.new_dataset_builder().with_data(&arr).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Open `path` (`a/b/c`) as a group, creating the missing parts.
pub fn ensure_group(file: &File, path: &str) -> Result<Group> {
    let mut g: Group = file.as_group()?;
    for part in path.split('/').filter(|s| !s.is_empty()) {
        g = match g.group(part) {
            Ok(x) => x,
            Err(_) => g.create_group(part)?,
        };
    }
    Ok(g)
}

/// Split `a/b/c` into (`a/b`, `c`).
fn split_path(path: &str) -> (&str, &str) {
    match path.trim_matches('/').rsplit_once('/') {
        Some((g, n)) => (g, n),
        None => ("", path.trim_matches('/')),
    }
}

/// A run file being written. Call [`RunFile::finish`] to complete and rename it; dropping it
/// unfinished leaves only the temporary file.
pub struct RunFile {
    file: File,
    tmp: PathBuf,
    path: PathBuf,
    steps: Vec<StepRecord>,
    trials: Vec<TrialRecord>,
    step_values: BTreeMap<String, Vec<f64>>,
    attributes: BTreeMap<String, f64>,
    maps: Vec<(String, Option<usize>, NavigationMap)>,
    matrices: Vec<(String, usize, usize, Vec<f64>)>,
    spikes: BTreeMap<Population, SpikeWriter>,
    synapses: Option<SynapseRecord>,
    error: Option<anyhow::Error>,
}

impl RunFile {
    /// Start the run file `path` (written as `path.tmp`).
    pub fn create(path: &Path, cfg: &ModelConfig, seed: u64, run_index: u64) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let tmp = temp_path(path);
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        write_str_attr(&file, "spikenav_version", env!("CARGO_PKG_VERSION"))?;
        write_str_attr(&file, "model", &cfg.to_toml_string())?;
        write_attr(&file, "seed", seed)?;
        write_attr(&file, "run_index", run_index)?;
        write_attr(&file, "magic", SONATA_MAGIC)?;
        file.new_attr_builder().with_data(&SONATA_VERSION[..]).create("version")?;
        write_task_attrs(&file.create_group("task")?, &cfg.task)?;
        let spikes_group = file.create_group("spikes")?;
        let mut spikes = BTreeMap::new();
        if cfg.spiking.is_some() {
            for pop in [Population::PlaceCells, Population::ActionCells] {
                spikes.insert(pop, SpikeWriter::create(&spikes_group, pop.name())?);
            }
        }
        file.flush()?;
        Ok(Self {
            file,
            tmp,
            path: path.to_path_buf(),
            steps: Vec::new(),
            trials: Vec::new(),
            step_values: BTreeMap::new(),
            attributes: BTreeMap::new(),
            maps: Vec::new(),
            matrices: Vec::new(),
            spikes,
            synapses: None,
            error: None,
        })
    }

    fn keep_error(&mut self, r: Result<()>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }

    /// Write everything buffered, close the file and rename it to its final name.
    pub fn finish(mut self) -> Result<PathBuf> {
        if let Some(e) = self.error.take() {
            return Err(e.context(format!("writing {}", self.tmp.display())));
        }
        let tmp = self.tmp.clone();
        let writing = || format!("writing {} (the file keeps its temporary name)", tmp.display());
        self.write_tables().with_context(writing)?;
        self.file.flush().with_context(writing)?;
        // The spike datasets' handles go first: HDF5 closes a file only when its last object
        // is closed, so with them open `close` would return before the last chunks are written
        // and their write errors (a full disk) would surface after the rename, or never.
        let RunFile { file, tmp, path, spikes, .. } = self;
        drop(spikes);
        file.close().with_context(|| format!("closing {} (the file keeps its temporary name)", tmp.display()))?;
        verify_readable(&tmp)?;
        std::fs::rename(&tmp, &path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
        Ok(path)
    }

    /// Give up on a run that failed (diverged, or its simulation returned an error): write what
    /// was recorded so far into the temporary file for inspection, close it and leave it under
    /// its temporary name, which `--resume` and `merge` never take for a finished run. Returns
    /// the temporary path.
    pub fn abandon(mut self) -> PathBuf {
        let _ = self.write_tables().and_then(|()| Ok(self.file.flush()?));
        let RunFile { file, tmp, .. } = self;
        let _ = file.close();
        tmp
    }

    fn write_tables(&mut self) -> Result<()> {
        let f = &self.file;
        let trials = f.create_group("trials")?;
        let tr = &self.trials;
        write_vec(&trials, "trial", &tr.iter().map(|t| t.trial).collect::<Vec<_>>())?;
        write_vec(&trials, "latency", &tr.iter().map(|t| t.latency).collect::<Vec<_>>())?;
        write_vec(&trials, "censored", &tr.iter().map(|t| t.censored).collect::<Vec<_>>())?;
        write_pairs(&trials, "start_cm", &tr.iter().map(|t| t.start_cm).collect::<Vec<_>>())?;
        write_vec(&trials, "optimal_latency", &tr.iter().map(|t| t.optimal_latency).collect::<Vec<_>>())?;
        write_vec(&trials, "wall_hits", &tr.iter().map(|t| t.wall_hits).collect::<Vec<_>>())?;

        let steps = f.create_group("steps")?;
        let st = &self.steps;
        write_vec(&steps, "trial", &st.iter().map(|s| s.trial).collect::<Vec<_>>())?;
        write_pairs(&steps, "position_cm", &st.iter().map(|s| s.position_cm).collect::<Vec<_>>())?;
        write_vec(&steps, "action_rad", &st.iter().map(|s| s.action_rad).collect::<Vec<_>>())?;
        write_vec(&steps, "greedy_rad", &st.iter().map(|s| s.greedy_rad).collect::<Vec<_>>())?;
        write_vec(&steps, "epsilon", &st.iter().map(|s| s.epsilon).collect::<Vec<_>>())?;
        write_vec(&steps, "reward", &st.iter().map(|s| s.reward).collect::<Vec<_>>())?;
        write_vec(&steps, "delta", &st.iter().map(|s| s.delta).collect::<Vec<_>>())?;

        for (path, values) in &self.step_values {
            let (g, name) = split_path(path);
            write_vec(&ensure_group(f, g)?, name, values)?;
        }
        for (prefix, trial, map) in &self.maps {
            let mut g = format!("{}/navigation_map", prefix.trim_matches('/'));
            if let Some(k) = trial {
                g.push_str(&format!("/trial_{k}"));
            }
            let g = ensure_group(f, &g)?;
            write_vec(&g, "x_cm", &map.x_cm)?;
            write_vec(&g, "y_cm", &map.y_cm)?;
            write_vec(&g, "angle_rad", &map.angle_rad)?;
        }
        for (path, rows, cols, data) in &self.matrices {
            let (g, name) = split_path(path);
            let arr = Array2::from_shape_vec((*rows, *cols), data.clone())?;
            ensure_group(f, g)?.new_dataset_builder().with_data(&arr).create(name)?;
        }
        for (name, v) in &self.attributes {
            write_attr(f, name, *v)?;
        }
        if let Some(s) = &self.synapses {
            s.write(f)?;
        }
        for w in self.spikes.values_mut() {
            w.write_buffer()?;
        }
        Ok(())
    }
}

impl Recorder for RunFile {
    fn step(&mut self, step: &StepRecord) {
        self.steps.push(*step);
    }
    fn trial(&mut self, trial: &TrialRecord) {
        self.trials.push(*trial);
    }
    fn step_value(&mut self, path: &str, value: f64) {
        self.step_values.entry(path.to_string()).or_default().push(value);
    }
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]) {
        let r = match self.spikes.get_mut(&population) {
            Some(w) => match w.push(times_ms, node_ids) {
                Ok(true) => self.file.flush().map_err(Into::into),
                Ok(false) => Ok(()),
                Err(e) => Err(e),
            },
            None => Err(anyhow!("spikes of {} reported to a run file of a model without spikes", population.name())),
        };
        self.keep_error(r);
    }
    fn navigation_map(&mut self, prefix: &str, trial: Option<usize>, map: &NavigationMap) {
        self.maps.push((prefix.to_string(), trial, map.clone()));
    }
    fn matrix(&mut self, path: &str, rows: usize, cols: usize, data: &[f64]) {
        self.matrices.push((path.to_string(), rows, cols, data.to_vec()));
    }
    fn attribute(&mut self, name: &str, value: f64) {
        self.attributes.insert(name.to_string(), value);
    }
    fn synapses(&mut self, record: &SynapseRecord) {
        self.synapses = Some(record.clone());
    }
}
