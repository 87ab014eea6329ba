//! The run file (docs/model.md §6; its layout is [`super::schema`]): a recorder
//! ([`TablesInMemory`]) that streams spikes to the file as they come and keeps every other
//! record in a [`MemoryRecorder`], written as tables when the run is finished.
//!
//! The file is written as `NAME.tmp` and renamed to `NAME` only when complete and every dataset
//! reads back with its checksum, so a file with the final name is always a finished run; one
//! writer per name ([`super::lock`]).

use super::h5::{
    commit, describe_datasets, ensure_group, split_path, temp_path, write_attr, write_map, write_matrix_raw,
    write_pairs, write_provenance, write_str_attr, write_task_attrs, write_vec,
};
use super::lock::{create_temp_h5, WriteLock};
use super::schema::{self, cells, root, steps, trials};
use super::sonata::{SpikeWriter, SONATA_MAGIC, SONATA_VERSION};
use crate::cells::{ActionRing, PlaceCells};
use crate::config::ModelConfig;
use crate::rng::{Purpose, RunId};
use crate::task::record::Population;
use crate::task::{MemoryRecorder, TablesInMemory};
use anyhow::{anyhow, Context, Result};
use hdf5::{File, Group};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A run file being written. Call [`RunFile::finish`] to complete and rename it; dropping it
/// unfinished leaves only the temporary file.
pub struct RunFile {
    file: File,
    tmp: PathBuf,
    path: PathBuf,
    /// Everything but the spikes, until the tables are written.
    tables: MemoryRecorder,
    spikes: BTreeMap<Population, SpikeWriter>,
    error: Option<anyhow::Error>,
    /// Held from before the temporary file exists until it has its final name.
    lock: WriteLock,
    /// Whether the final name may replace an existing file ([`Self::replacing`]).
    replace: bool,
}

impl RunFile {
    /// Start the run file `path` (written as `path.tmp`).
    pub fn create(path: &Path, cfg: &ModelConfig, seed: u64, run_index: u64) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let lock = WriteLock::acquire(path)?;
        let tmp = temp_path(path);
        let file = create_temp_h5(&tmp, &lock)?;
        write_provenance(&file)?;
        write_str_attr(&file, root::MODEL, &cfg.to_toml_string())?;
        write_attr(&file, root::SEED, seed)?;
        write_attr(&file, root::RUN_INDEX, run_index)?;
        write_attr(&file, root::MAGIC, SONATA_MAGIC)?;
        file.new_attr_builder().with_data(&SONATA_VERSION[..]).create(root::SONATA_VERSION)?;
        match &cfg.brzosko {
            Some(b) => super::brzosko::write_description(&file, b)?,
            None => {
                write_task_attrs(&file, &cfg.task)?;
                write_cells(&file, cfg, RunId::new(seed, run_index))?;
            }
        }
        let spikes_group = file.create_group(schema::SPIKES)?;
        let mut spikes = BTreeMap::new();
        if cfg.has_spikes() {
            for pop in [Population::PlaceCells, Population::ActionCells] {
                spikes.insert(
                    pop,
                    SpikeWriter::create(&spikes_group, schema::population(pop), cfg.recording.gzip_spikes)?,
                );
            }
        }
        file.flush()?;
        Ok(Self {
            file,
            tmp,
            path: path.to_path_buf(),
            tables: MemoryRecorder::new(),
            spikes,
            error: None,
            lock,
            replace: false,
        })
    }

    /// Let [`Self::finish`] replace a file that has the final name (`--force`, or a run of a
    /// locked experiment folder, whose files are the folder's): by default the final name is
    /// given only if still free ([`super::h5::commit`]).
    pub fn replacing(mut self, yes: bool) -> Self {
        self.replace = yes;
        self
    }

    /// Store the digest of the experiment the run belongs to (`/@experiment_digest`), under
    /// the file's attribute digests like every attribute.
    pub fn set_experiment_digest(&self, digest: &str) -> Result<()> {
        write_str_attr(&self.file, root::EXPERIMENT_DIGEST, digest)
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
        super::h5::write_attribute_digests(&self.file).with_context(writing)?;
        self.file.flush().with_context(writing)?;
        // The spike datasets' handles go first: HDF5 closes a file only when its last object
        // is closed, so with them open `close` would return before the last chunks are written
        // and their write errors (a full disk) would surface after the rename, or never.
        let RunFile { file, tmp, path, spikes, lock, replace, .. } = self;
        drop(spikes);
        file.close().with_context(|| format!("closing {} (the file keeps its temporary name)", tmp.display()))?;
        commit(&tmp, &path, replace)?;
        drop(lock);
        Ok(path)
    }

    /// Give up on a run that failed (diverged, or its simulation returned an error): write what
    /// was recorded so far into the temporary file for inspection, close it and leave it under
    /// its temporary name, which `--resume` and `merge` never take for a finished run. Returns
    /// the temporary path.
    pub fn abandon(mut self) -> PathBuf {
        let _ = self.write_tables().and_then(|()| Ok(self.file.flush()?));
        let RunFile { file, tmp, lock, .. } = self;
        let _ = file.close();
        drop(lock);
        tmp
    }

    fn write_tables(&mut self) -> Result<()> {
        let (f, t) = (&self.file, &self.tables);
        let (g, tr) = (f.create_group(trials::GROUP)?, &t.trials);
        write_field(&g, trials::TRIAL, tr, |t| t.trial)?;
        write_field(&g, trials::LATENCY, tr, |t| t.latency)?;
        write_field(&g, trials::CENSORED, tr, |t| t.censored)?;
        write_pairs(&g, trials::START_CM, &tr.iter().map(|t| t.start_cm).collect::<Vec<_>>())?;
        write_field(&g, trials::OPTIMAL_LATENCY, tr, |t| t.optimal_latency)?;
        write_field(&g, trials::WALL_HITS, tr, |t| t.wall_hits)?;

        let (g, st) = (f.create_group(steps::GROUP)?, &t.steps);
        write_field(&g, steps::TRIAL, st, |s| s.trial)?;
        write_pairs(&g, steps::POSITION_CM, &st.iter().map(|s| s.position_cm).collect::<Vec<_>>())?;
        write_field(&g, steps::ACTION_RAD, st, |s| s.action_rad)?;
        write_field(&g, steps::GREEDY_RAD, st, |s| s.greedy_rad)?;
        write_field(&g, steps::EPSILON, st, |s| s.epsilon)?;
        write_field(&g, steps::REWARD, st, |s| s.reward)?;
        write_field(&g, steps::DELTA, st, |s| s.delta)?;
        write_columns(f, &schema::SHADOW_STEP, &t.shadow_steps)?;
        write_columns(f, &schema::SPIKING_STEP, &t.spiking_steps)?;
        write_columns(f, &schema::DRIVEN_TRIAL, &t.driven_trials)?;
        write_columns(f, &schema::DRIVEN_STEP, &t.driven_steps)?;

        for (&trial, map) in &t.maps {
            write_map(f, &schema::map_group(trial), map)?;
        }
        if let Some(s) = &t.shadow_final {
            write_map(f, schema::SHADOW_NAVIGATION_MAP, &s.map)?;
            let (g, name) = split_path(schema::SHADOW_WEIGHTS_FINAL);
            write_matrix_raw(&ensure_group(f, g)?, name, s.weights.rows, s.weights.cols, &s.weights.data)?;
        }
        if let Some(w) = &t.final_weights {
            let (g, name) = split_path(schema::WEIGHTS_FINAL);
            write_matrix_raw(&ensure_group(f, g)?, name, w.rows, w.cols, &w.data)?;
        }
        if let Some(r) = &t.spiking_run {
            for c in &schema::SPIKING_RUN {
                write_attr(f, c.0, schema::get(c, r))?;
            }
        }
        if let Some(c) = &t.calibration {
            use schema::calibration as cal;
            let g = ensure_group(f, cal::GROUP)?;
            write_str_attr(&g, cal::SOURCE, &c.source)?;
            write_str_attr(&g, cal::INPUTS, &c.inputs)?;
            write_str_attr(&g, cal::HASH, &c.hash)?;
            write_attr(&g, cal::DT_MS, c.dt_ms)?;
            let (_, name) = split_path(cal::BUMP_PER_STEP);
            write_vec(&g, name, &c.bump_per_step)?;
        }
        if let Some(s) = &t.synapses {
            super::synapses::write(f, s)?;
        }
        for w in self.spikes.values_mut() {
            w.write_buffer()?;
        }
        describe_datasets(f)
    }
}

/// `/cells`: the place-field centres c_j and the action cells' preferred directions φ_i of this
/// run, built as the models build them (the centres of a random layout come from the run's
/// layout stream), so that a run file can be read without the model code.
fn write_cells(f: &File, cfg: &ModelConfig, run: RunId) -> Result<()> {
    let place = PlaceCells::new(&cfg.place_cells, cfg.task.arena_cm, &mut run.stream(Purpose::Layout));
    let ring = ActionRing::new(cfg.action_cells.n_ac, cfg.action_cells.sigma_ac_deg);
    let preferred: Vec<f64> = (0..ring.len()).map(|i| ring.preferred(i)).collect();
    write_pairs(&ensure_group(f, cells::PLACE_CELLS)?, cells::CENTRE_CM, place.centres())?;
    write_vec(&ensure_group(f, cells::ACTION_CELLS)?, cells::PREFERRED_RAD, &preferred)
}

/// The dataset `name` of one field of every record.
fn write_field<R, T: hdf5::H5Type>(g: &Group, name: &str, records: &[R], field: impl Fn(&R) -> T) -> Result<()> {
    write_vec(g, name, &records.iter().map(field).collect::<Vec<_>>())
}

/// One dataset per column of `records` (none when there are no records).
fn write_columns<R: Copy>(f: &File, columns: &[schema::Column<R>], records: &[R]) -> Result<()> {
    if records.is_empty() {
        return Ok(());
    }
    for c in columns {
        let (g, name) = split_path(c.0);
        write_vec(&ensure_group(f, g)?, name, &records.iter().map(|r| schema::get(c, r)).collect::<Vec<_>>())?;
    }
    Ok(())
}

impl TablesInMemory for RunFile {
    fn tables(&mut self) -> &mut MemoryRecorder {
        &mut self.tables
    }
    fn spikes(&mut self, population: Population, times_ms: &[f64], node_ids: &[u64]) {
        let r = match self.spikes.get_mut(&population) {
            Some(w) => match w.push(times_ms, node_ids) {
                Ok(true) => self.file.flush().map_err(Into::into),
                Ok(false) => Ok(()),
                Err(e) => Err(e),
            },
            None => Err(anyhow!(
                "spikes of {} reported to a run file of a model without spikes",
                schema::population(population)
            )),
        };
        self.keep_error(r);
    }
}
