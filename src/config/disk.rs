//! What a run or an experiment will write, estimated before anything is simulated, beside the
//! memory estimate of [`super::budget`]: an output that cannot fit in the free space of the
//! filesystem it goes to is refused up front, with the estimate and the option that drives it,
//! instead of a disk-full error after minutes or hours of work.
//!
//! Memory is refused on the worst case (every trial censored at `task.max_steps`), because an
//! allocation abort loses everything. On disk the worst case is far from what runs write — a
//! learning agent's trials take tens of steps, not `max_steps` — and a run that stops on a full
//! disk keeps its `.tmp` and says so. So a run is refused only when even its *least* output
//! (every trial ended after one action step) exceeds the free space: such a run can never be
//! written. When only the worst case exceeds it, the caller is warned (see [`warning`]).
//!
//! The byte counts are lower estimates measured on this code's run files (`ls -l` of
//! `spikenav run` outputs): the smallest run file of a shipped model is 169 kB (spiking, 1 trial),
//! a recorded action step adds ≈ 377 B of `/steps` and per-step series, a spike 16 B (an f64 time and a
//! u64 node id, SONATA).

use super::{ConfigError, ModelConfig};
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::Path;

/// Bytes every run file has whatever it records (model text, cell tables, final weights, HDF5
/// structure): below the smallest measured (169 kB: spiking, 1 trial; rate 292 kB).
pub const RUN_FILE_FLOOR_BYTES: f64 = 128.0 * 1024.0;
/// Bytes per recorded action step in `/steps` and the per-step series (measured ≈ 377 B on the
/// spiking model, 1 → 3 trials).
pub const DISK_BYTES_PER_STEP: f64 = 256.0;
/// Bytes per recorded spike: an f64 time and a u64 node id (`/spikes/<population>`).
pub const DISK_BYTES_PER_SPIKE: f64 = 16.0;
/// The best gzip ratio of spike rasters (`recording.gzip_spikes`, "4-5x smaller").
pub const GZIP_SPIKES_MAX_RATIO: f64 = 5.0;
/// Bytes per value of a synapse-monitor sample on disk (tags and weights stored as f64; the
/// lower estimate takes half of that for HDF5's compression of chunked series).
pub const DISK_BYTES_PER_MONITOR_VALUE: f64 = 4.0;
/// Samples per monitored action step: the three phase boundaries.
const MONITOR_SAMPLES_PER_STEP: f64 = 3.0;

/// The estimate of one run's file.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskEstimate {
    /// Bytes written whatever the trials do.
    pub fixed_bytes: f64,
    /// Bytes per action step of every trial (step tables).
    pub step_bytes: f64,
    /// Expected bytes per action step of a trial whose spikes are recorded, and how many trials
    /// are (`--record-spikes`).
    pub spike_step_bytes: f64,
    pub spike_trials: f64,
    /// Bytes per action step of a monitored trial, and how many trials are monitored.
    pub monitor_step_bytes: f64,
    pub monitor_trials: f64,
    pub trials: f64,
    pub max_steps: f64,
}

impl DiskEstimate {
    /// Bytes of the run file when every trial ends after `steps_per_trial` action steps.
    pub fn bytes_at(&self, steps_per_trial: f64) -> f64 {
        self.fixed_bytes
            + steps_per_trial
                * (self.trials * self.step_bytes
                    + self.spike_trials * self.spike_step_bytes
                    + self.monitor_trials * self.monitor_step_bytes)
    }

    /// The least the run can write: every trial ended after one action step.
    pub fn least(&self) -> f64 {
        self.bytes_at(1.0)
    }

    /// The most: every trial censored at `task.max_steps` (what the memory estimate assumes).
    pub fn most(&self) -> f64 {
        self.bytes_at(self.max_steps)
    }

    /// What drives the estimate, in the options and keys that set it, for an error or warning.
    pub fn drivers(&self, cfg: &ModelConfig) -> String {
        let mut d = format!(
            "trials = {} (--trials), each of 1 to task.max_steps = {} steps at ≥ {} B per step",
            self.trials,
            cfg.task.max_steps,
            super::fmt_num(self.step_bytes)
        );
        if self.spike_trials > 0.0 {
            let which = if cfg.recording.spike_all_trials {
                "all".to_string()
            } else {
                format!("{} trials", self.spike_trials)
            };
            d += &format!(
                "; spikes of {which} (--record-spikes, recording.spike_trials/spike_all_trials) at ≈ {} per step",
                bytes(self.spike_step_bytes)
            );
        }
        if self.monitor_trials > 0.0 {
            d += &format!(
                "; synapse monitors of {} trials (--record-synapses, --synapse-trials) at ≈ {} per step",
                self.monitor_trials,
                bytes(self.monitor_step_bytes)
            );
        }
        d
    }
}

/// Estimate the run file of `trials` trials of `cfg`.
pub fn estimate(cfg: &ModelConfig, trials: usize) -> DiskEstimate {
    let n_pc = (cfg.place_cells.n_per_side as f64).powi(2);
    let n_ac = cfg.action_cells.n_ac as f64;
    let t = trials as f64;
    let fixed_bytes = RUN_FILE_FLOOR_BYTES;
    let (mut spike_step_bytes, mut spike_trials) = (0.0, 0.0);
    if let Some(s) = &cfg.spiking {
        spike_trials = if cfg.recording.spike_all_trials {
            t
        } else {
            cfg.recording.spike_trials.iter().filter(|&&k| k <= trials).count() as f64
        };
        // The evaluation phase's expected spikes: the place fields' summed rate at a point of
        // the grid (ρ_max Σ exp(−d²/2σ²) ≈ ρ_max (1 + √(2π) σ/spacing)², at most N_PC ρ_max) and
        // the action cells at their zero-input baseline rate. The generalisation phase's spikes
        // are left out (a lower estimate).
        let p = &cfg.place_cells;
        let fields = (1.0 + (2.0 * std::f64::consts::PI).sqrt() * p.sigma_pc_cm / p.spacing_cm).powi(2).min(n_pc);
        let eval_s = cfg.theta.evaluation_ms / 1000.0;
        let spikes = (p.rho_max_hz * fields + n_ac * s.baseline_rate_hz) * eval_s;
        let gzip = if cfg.recording.gzip_spikes { GZIP_SPIKES_MAX_RATIO } else { 1.0 };
        spike_step_bytes = spikes * DISK_BYTES_PER_SPIKE / gzip;
    }
    let (mut monitor_step_bytes, mut monitor_trials) = (0.0, 0.0);
    if let Some(m) = &cfg.recording.synapses {
        monitor_trials = if m.trials.is_empty() { t } else { m.trials.iter().filter(|&&k| k <= trials).count() as f64 };
        let values = 2.0 * (m.pairs.len() + m.strongest) as f64 + if m.tag_field { n_pc } else { 0.0 };
        monitor_step_bytes = MONITOR_SAMPLES_PER_STEP * values * DISK_BYTES_PER_MONITOR_VALUE;
    }
    DiskEstimate {
        fixed_bytes,
        step_bytes: DISK_BYTES_PER_STEP,
        spike_step_bytes,
        spike_trials,
        monitor_step_bytes,
        monitor_trials,
        trials: t,
        max_steps: cfg.task.max_steps as f64,
    }
}

/// Free bytes for an unprivileged writer on the filesystem that `path` goes to (`statvfs` of
/// `path`, or of the nearest folder above it that exists); `None` when it cannot be asked.
pub fn free_bytes(path: &Path) -> Option<f64> {
    let mut dir = path;
    loop {
        if std::fs::symlink_metadata(dir).is_ok() {
            break;
        }
        match dir.parent() {
            Some(up) if !up.as_os_str().is_empty() => dir = up,
            _ => {
                dir = Path::new(".");
                break;
            }
        }
    }
    let c = CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is NUL-terminated and outlives the call; statvfs fills `st` on success only.
    if unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) } != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so `st` is initialised.
    let st = unsafe { st.assume_init() };
    Some(st.f_bavail as f64 * st.f_frsize as f64)
}

/// A byte count for a message, in the unit that reads best.
pub fn bytes(b: f64) -> String {
    const K: f64 = 1024.0;
    if b >= K * K * K {
        format!("{:.3} GiB", b / (K * K * K))
    } else if b >= K * K {
        format!("{:.1} MiB", b / (K * K))
    } else {
        format!("{:.0} kiB", b / K)
    }
}

/// Refuse `runs` run files of estimate `e` going to `path` (`flag` names it) when their least
/// output exceeds `free` bytes; `what` says what they are ("the run", "42 runs of model m"),
/// `drivers` what sets the estimate.
pub fn check_against(
    least: f64,
    free: f64,
    path: &Path,
    flag: &str,
    what: &str,
    drivers: &str,
) -> Result<(), ConfigError> {
    if least > free {
        return Err(ConfigError::out_of_range(
            "estimated disk use",
            &format!("at least {} for {what} (every trial ended after one step)", bytes(least)),
            &format!(
                "≤ the {} free on the filesystem of {flag} {} (statvfs); driven by {drivers}",
                bytes(free),
                path.display()
            ),
        ));
    }
    Ok(())
}

/// The warning for output whose worst case (`most` bytes) exceeds the `free` bytes although its
/// least fits: printed, not refused (module docs).
pub fn warning(most: f64, free: f64, path: &Path, what: &str) -> Option<String> {
    (most > free).then(|| {
        format!(
            "warning: {what} may write up to {} (every trial censored at task.max_steps) to {}, which has {} free",
            bytes(most),
            path.display(),
            bytes(free)
        )
    })
}

/// [`check_against`] for one run file at `path` against the free space of its filesystem;
/// returns the warning of [`warning`], if any. A filesystem that cannot be asked is not checked.
pub fn check_run(cfg: &ModelConfig, trials: usize, path: &Path, flag: &str) -> Result<Option<String>, ConfigError> {
    let Some(free) = free_bytes(path) else { return Ok(None) };
    let e = estimate(cfg, trials);
    check_against(e.least(), free, path, flag, "the run", &e.drivers(cfg))?;
    Ok(warning(e.most(), free, path, "the run"))
}

#[cfg(test)]
mod tests {
    use super::super::budget::tests::model;
    use super::*;

    #[test]
    fn spikes_and_monitors_add_per_recorded_trial() {
        let cfg = model("spiking.toml", &[]);
        let plain = estimate(&cfg, 100);
        assert_eq!(plain.spike_trials, 0.0);
        let all = estimate(&model("spiking.toml", &["recording.spike_all_trials=true"]), 100);
        assert_eq!(all.spike_trials, 100.0);
        // 400 place cells' summed field rate ≈ 22.6 × 100 Hz plus 72 ACs at 100 Hz, for 50 ms.
        let spikes = all.spike_step_bytes / DISK_BYTES_PER_SPIKE;
        assert!((spikes - (100.0 * 22.62 + 72.0 * 100.0) * 0.05).abs() < 1.0, "{spikes}");
        assert!(all.least() > plain.least() + 99.0 * all.spike_step_bytes);
        let mut rate = model("rate.toml", &[]);
        rate.recording.spike_all_trials = true;
        let rate = estimate(&rate, 100);
        assert_eq!(rate.spike_step_bytes, 0.0, "the rate model has no spikes");
    }

    #[test]
    fn a_run_whose_least_output_exceeds_the_free_space_is_refused_naming_its_drivers() {
        let cfg = model("spiking.toml", &["recording.spike_all_trials=true"]);
        let e = estimate(&cfg, 5000);
        let err = check_against(e.least(), e.least() * 0.9, Path::new("x.h5"), "--out", "the run", &e.drivers(&cfg))
            .unwrap_err()
            .to_string();
        for needle in ["estimated disk use", "--trials", "--record-spikes", "--out x.h5", "statvfs"] {
            assert!(err.contains(needle), "`{needle}` not in {err}");
        }
        assert!(check_against(e.least(), e.least() * 1.1, Path::new("x.h5"), "--out", "the run", "").is_ok());
        assert!(warning(e.most(), e.least() * 1.1, Path::new("x.h5"), "the run").is_some());
    }

    #[test]
    fn the_free_space_of_a_missing_path_is_its_nearest_existing_folders() {
        let here = free_bytes(Path::new(".")).unwrap();
        let below = free_bytes(Path::new("no/such/folder/run.h5")).unwrap();
        assert!(here > 0.0 && (below / here - 1.0).abs() < 0.01, "{here} vs {below}");
    }
}
