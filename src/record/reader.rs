//! The one reader of run files: experiment summaries, the runner's resume check and `merge`
//! read finished runs through it, and [`RunFileReader::read_all`] gives back the same
//! [`MemoryRecorder`] an in-memory run gives (spikes excepted), which is how the schema's
//! writer and reader are checked against each other (`tests/runfile_schema.rs`).

use super::h5::{has_path, read_map, read_str_attr, verify_datasets};
use super::schema::{self, root, steps, trials};
use crate::task::memory::{Matrix, ShadowFinal};
use crate::task::record::{CalibrationRecord, DrivenTrialRecord, StepRecord, TrialRecord};
use crate::task::{MemoryRecorder, NavigationMap};
use anyhow::{ensure, Context, Result};
use hdf5::{File, Group};
use std::path::{Path, PathBuf};

/// Open any HDF5 file spikenav wrote (a run file, a summary) for reading, after checking it
/// is a regular file and that every dataset reads back with its checksum; errors name the file.
pub fn open_checked(path: &Path) -> Result<File> {
    let meta = std::fs::metadata(path).with_context(|| format!("opening {}", path.display()))?;
    ensure!(
        meta.is_file(),
        "{} is not a regular file (a FIFO, a device or a folder): not a spikenav file",
        path.display()
    );
    let file = File::open(path).with_context(|| format!("opening {}: not a readable HDF5 file", path.display()))?;
    verify_datasets(&file).with_context(|| format!("{} is damaged", path.display()))?;
    Ok(file)
}

/// A run file opened for reading.
pub struct RunFileReader {
    file: File,
    path: PathBuf,
}

fn pairs(g: &Group, name: &str) -> Result<Vec<[f64; 2]>> {
    let flat: Vec<f64> = g.dataset(name)?.read_raw()?;
    ensure!(flat.len().is_multiple_of(2), "{name} is not n × 2");
    Ok(flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect())
}

fn matrix(f: &File, path: &str) -> Result<Matrix> {
    let d = f.dataset(path).with_context(|| format!("dataset {path}"))?;
    let shape = d.shape();
    ensure!(shape.len() == 2, "{path} is not a matrix");
    Ok(Matrix { rows: shape[0], cols: shape[1], data: d.read_raw()? })
}

/// Fill one field of `records` per column present in the file; `n` records, none when no
/// column is there (a model that does not report this record).
fn read_columns<R: Copy + Default>(f: &File, columns: &[schema::Column<R>], n: usize) -> Result<Vec<R>> {
    if !columns.iter().any(|c| has_path(f, c.0)) {
        return Ok(Vec::new());
    }
    let mut out = vec![R::default(); n];
    for c in columns {
        let v: Vec<f64> = f.dataset(c.0).with_context(|| format!("dataset {}", c.0))?.read_raw()?;
        ensure!(v.len() == n, "{} has {} values for {n} steps", c.0, v.len());
        for (r, x) in out.iter_mut().zip(v) {
            *(c.1)(r) = x;
        }
    }
    Ok(out)
}

impl RunFileReader {
    /// Open a run file and check it whole: a regular file (a FIFO would block the reader)
    /// whose every dataset passes its checksum ([`verify_datasets`]), so damage anywhere in
    /// it is an error naming the file and the dataset, whatever the caller reads next.
    pub fn open(path: &Path) -> Result<Self> {
        let file = open_checked(path)?;
        Ok(Self { file, path: path.to_path_buf() })
    }

    /// Open a run file to read its attributes only, without checking its datasets (a cheap look
    /// at many files; [`Self::open`] for anything that reads data).
    pub fn open_unverified(path: &Path) -> Result<Self> {
        let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
        Ok(Self { file, path: path.to_path_buf() })
    }

    /// The resolved model text the run was made with.
    pub fn model_text(&self) -> Result<String> {
        read_str_attr(&self.file, root::MODEL)
    }

    /// The digest of the experiment the run was written for (`/@experiment_digest`), `None` for
    /// a run outside an experiment folder or written before the attribute existed.
    pub fn experiment_digest(&self) -> Result<Option<String>> {
        if !self.file.attr_names()?.iter().any(|n| n == root::EXPERIMENT_DIGEST) {
            return Ok(None);
        }
        read_str_attr(&self.file, root::EXPERIMENT_DIGEST).map(Some)
    }

    pub fn seed(&self) -> Result<u64> {
        Ok(self.file.attr(root::SEED)?.read_scalar()?)
    }

    pub fn run_index(&self) -> Result<u64> {
        Ok(self.file.attr(root::RUN_INDEX)?.read_scalar()?)
    }

    /// The trial table.
    pub fn trials(&self) -> Result<Vec<TrialRecord>> {
        let g = self.file.group(trials::GROUP)?;
        let trial: Vec<u32> = g.dataset(trials::TRIAL)?.read_raw()?;
        let latency: Vec<u32> = g.dataset(trials::LATENCY)?.read_raw()?;
        let censored: Vec<bool> = g.dataset(trials::CENSORED)?.read_raw()?;
        let start = pairs(&g, trials::START_CM)?;
        let optimal: Vec<u32> = g.dataset(trials::OPTIMAL_LATENCY)?.read_raw()?;
        let walls: Vec<u32> = g.dataset(trials::WALL_HITS)?.read_raw()?;
        let n = latency.len();
        ensure!(
            [trial.len(), censored.len(), start.len(), optimal.len(), walls.len()].iter().all(|&l| l == n),
            "{}: the columns of /{} differ in length: the file is damaged",
            self.path.display(),
            trials::GROUP
        );
        Ok((0..n)
            .map(|i| TrialRecord {
                trial: trial[i],
                latency: latency[i],
                censored: censored[i],
                start_cm: start[i],
                optimal_latency: optimal[i],
                wall_hits: walls[i],
            })
            .collect())
    }

    /// The per-trial records of a model that moves itself (`/trials/goal_index`,
    /// `time_to_goal_ms`, …), one per trial of [`Self::trials`]; empty for a step-task model.
    pub fn driven_trials(&self, trials: usize) -> Result<Vec<DrivenTrialRecord>> {
        read_columns(&self.file, &schema::DRIVEN_TRIAL, trials)
    }

    /// The step table.
    pub fn steps(&self) -> Result<Vec<StepRecord>> {
        let g = self.file.group(steps::GROUP)?;
        let trial: Vec<u32> = g.dataset(steps::TRIAL)?.read_raw()?;
        let position = pairs(&g, steps::POSITION_CM)?;
        let col = |name: &str| -> Result<Vec<f64>> {
            let v: Vec<f64> = g.dataset(name)?.read_raw()?;
            ensure!(v.len() == trial.len(), "/{}/{name} has {} rows, not {}", steps::GROUP, v.len(), trial.len());
            Ok(v)
        };
        let (action, greedy, epsilon) = (col(steps::ACTION_RAD)?, col(steps::GREEDY_RAD)?, col(steps::EPSILON)?);
        let (reward, delta) = (col(steps::REWARD)?, col(steps::DELTA)?);
        ensure!(position.len() == trial.len(), "/{}/{} has the wrong length", steps::GROUP, steps::POSITION_CM);
        Ok((0..trial.len())
            .map(|i| StepRecord {
                trial: trial[i],
                position_cm: position[i],
                action_rad: action[i],
                greedy_rad: greedy[i],
                epsilon: epsilon[i],
                reward: reward[i],
                delta: delta[i],
            })
            .collect())
    }

    /// The agent's navigation map: the final one (`None`) or the one after trial K.
    pub fn navigation_map(&self, trial: Option<usize>) -> Result<NavigationMap> {
        read_map(&self.file, &schema::map_group(trial))
    }

    /// Everything the run recorded but its spikes, as the records the run reported.
    pub fn read_all(&self) -> Result<MemoryRecorder> {
        let f = &self.file;
        let mut m = MemoryRecorder::new();
        m.trials = self.trials()?;
        m.steps = self.steps()?;
        m.spiking_steps = read_columns(f, &schema::SPIKING_STEP, m.steps.len())?;
        m.shadow_steps = read_columns(f, &schema::SHADOW_STEP, m.steps.len())?;
        m.driven_trials = self.driven_trials(m.trials.len())?;
        let motion = schema::DRIVEN_STEP[0].0;
        if has_path(f, motion) {
            m.driven_steps = read_columns(f, &schema::DRIVEN_STEP, f.dataset(motion)?.size())?;
        }
        if schema::SPIKING_RUN.iter().any(|c| f.attr(c.0).is_ok()) {
            let mut r = Default::default();
            for c in &schema::SPIKING_RUN {
                *(c.1)(&mut r) = f.attr(c.0)?.read_scalar()?;
            }
            m.spiking_run = Some(r);
        }
        if has_path(f, schema::calibration::GROUP) {
            use schema::calibration as cal;
            let g = f.group(cal::GROUP)?;
            m.calibration = Some(CalibrationRecord {
                source: read_str_attr(&g, cal::SOURCE)?,
                inputs: read_str_attr(&g, cal::INPUTS)?,
                hash: read_str_attr(&g, cal::HASH)?,
                dt_ms: g.attr(cal::DT_MS)?.read_scalar()?,
                bump_per_step: f.dataset(cal::BUMP_PER_STEP)?.read_raw()?,
            });
        }
        // A model that moves itself stores no navigation map (its policy is its weights).
        if has_path(f, schema::map::GROUP) {
            let trial_maps = f.group(schema::map::GROUP)?.member_names()?;
            for k in trial_maps.iter().filter_map(|n| n.strip_prefix(schema::map::TRIAL_PREFIX)?.parse().ok()) {
                m.maps.insert(Some(k), self.navigation_map(Some(k))?);
            }
            m.maps.insert(None, self.navigation_map(None)?);
        }
        m.final_weights = Some(matrix(f, schema::WEIGHTS_FINAL)?);
        if has_path(f, schema::SHADOW_WEIGHTS_FINAL) {
            m.shadow_final = Some(ShadowFinal {
                weights: matrix(f, schema::SHADOW_WEIGHTS_FINAL)?,
                map: read_map(f, schema::SHADOW_NAVIGATION_MAP)?,
            });
        }
        let n_pc = m.final_weights.as_ref().map_or(0, |w| w.cols);
        m.synapses = super::synapses::read(f, n_pc)?;
        Ok(m)
    }
}

impl RunFileReader {
    /// The SONATA spikes of `population` (`/spikes/<population>/{timestamps, node_ids}`), or
    /// `None` when the run recorded none (a rate model's file has no `/spikes/<population>`).
    pub fn spikes(&self, population: crate::task::record::Population) -> Result<Option<(Vec<f64>, Vec<u64>)>> {
        let group = format!("{}/{}", schema::SPIKES, schema::population(population));
        if !has_path(&self.file, &group) {
            return Ok(None);
        }
        let g = self.file.group(&group)?;
        let times: Vec<f64> = g.dataset("timestamps")?.read_raw()?;
        let ids: Vec<u64> = g.dataset("node_ids")?.read_raw()?;
        ensure!(times.len() == ids.len(), "{}: /{group} timestamps and node_ids differ in length", self.path.display());
        Ok(Some((times, ids)))
    }
}
