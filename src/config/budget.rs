//! What a run will cost, estimated before anything is allocated or simulated: memory (cells,
//! synapses with their weights and tags or traces, the per-step tables the run file buffers,
//! navigation maps, synapse monitors) and simulated work (action steps, integration steps). A run whose worst
//! case (every trial censored at `task.max_steps`) needs more memory than the machine has
//! available, or more work than the ceilings below, is refused with the estimate and the
//! parameters that drive it — instead of an allocation abort, a panic on overflow, or a run
//! that would not end this week (a theta phase of 1e300 ms).
//!
//! The byte counts per item are upper estimates measured on this code (`spikenav run … `
//! prints its peak memory): the spiking model takes ≈33 bytes per PC→AC synapse (weights, tags,
//! the deferred-update log, the copies the run file takes), the rate model ≈24.

use super::{fmt_num, fmt_num as n, ConfigError, ModelConfig};

/// Bytes per PC→AC synapse: weights, tags (spiking) or trace (rate), the transposed copy of
/// the weights the run file stores (measured ≈33 B spiking, ≈24 B rate).
pub const BYTES_PER_SYNAPSE: f64 = 48.0;
/// Extra bytes per synapse of the shadow rate model (`--shadow`): its weights, trace and copy.
pub const BYTES_PER_SHADOW_SYNAPSE: f64 = 32.0;
/// Bytes per action-cell pair (spiking: ring weights and the read-out smoothing kernel).
pub const BYTES_PER_AC_PAIR: f64 = 16.0;
/// Bytes per recorded action step: `/steps/*` and up to nine per-step series, with the
/// doubling slack of growing vectors.
pub const BYTES_PER_STEP: f64 = 288.0;
/// Bytes per navigation-map point (x, y, angle), per stored map.
pub const BYTES_PER_MAP_POINT: f64 = 24.0;
/// Bytes per synapse-monitor sample besides its values: time, boundary code, trial, step.
pub const BYTES_PER_MONITOR_SAMPLE: f64 = 32.0;
/// Samples per monitored action step: the three phase boundaries.
pub const MONITOR_SAMPLES_PER_STEP: f64 = 3.0;
/// Fixed cost of a process: code, HDF5, spike batches (64 k spikes × 2 populations).
pub const BYTES_FIXED: f64 = 32.0 * 1024.0 * 1024.0;
/// Memory assumed when `/proc/meminfo` cannot be read.
pub const FALLBACK_MEMORY_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Ceiling on synapse updates per run (action steps × N_PC × N_AC), about three hours of one
/// core at the ≈10⁹ updates per second the rate model runs at.
pub const MAX_SYNAPSE_UPDATES: f64 = 1e13;
/// Ceiling on LIF cell updates per run (integration steps × N_AC), about three hours of one
/// core at the ≈10⁹ cell updates per second `spikenav bench` measures (1300 simulated s per
/// wall s × 10⁴ steps × 72 cells).
pub const MAX_CELL_UPDATES: f64 = 1e13;

/// The estimate for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub n_pc: f64,
    pub n_ac: f64,
    /// Worst-case bytes held at once.
    pub bytes: f64,
    /// Worst-case action steps (trials × max_steps) plus navigation-map evaluations.
    pub action_steps: f64,
    /// Worst-case integration steps of the spiking model (0 for the rate model).
    pub dt_steps: f64,
    /// Worst-case size of the run file (bytes); `None` where it is not estimated yet (the
    /// 2003 model's kinds).
    pub file_bytes: Option<f64>,
}

impl Estimate {
    pub fn synapses(&self) -> f64 {
        self.n_pc * self.n_ac
    }
}

/// Estimate a run of `trials` trials of `cfg` (with the shadow rate model when `shadow`).
/// Computed in floating point, so no product can overflow.
pub fn estimate(cfg: &ModelConfig, trials: usize, shadow: bool) -> Estimate {
    let n_pc = (cfg.place_cells.n_per_side as f64).powi(2);
    let n_ac = cfg.action_cells.n_ac as f64;
    let synapses = n_pc * n_ac;
    let max_steps = trials as f64 * cfg.task.max_steps as f64;
    let map_points = (cfg.navigation_map.n_per_side as f64).powi(2);
    let maps = cfg.recording.map_trials.iter().filter(|&&k| k <= trials).count() as f64 + 1.0;
    let per_synapse = BYTES_PER_SYNAPSE + if shadow { BYTES_PER_SHADOW_SYNAPSE } else { 0.0 };
    let mut bytes = BYTES_FIXED
        + synapses * per_synapse
        + max_steps * BYTES_PER_STEP
        + maps * map_points * BYTES_PER_MAP_POINT * if shadow { 2.0 } else { 1.0 }
        + (n_pc + n_ac) * 64.0;
    if let Some(m) = &cfg.recording.synapses {
        // Every monitored trial censored: 3 samples per step of tag and weight per pair (and
        // the tag field's N_PC values), held by the recorder and copied once more while the run
        // file writes them.
        let trials_monitored =
            if m.trials.is_empty() { trials as f64 } else { m.trials.iter().filter(|&&k| k <= trials).count() as f64 };
        let pairs = (m.pairs.len() + m.strongest) as f64;
        let per_sample = BYTES_PER_MONITOR_SAMPLE + 16.0 * pairs + if m.tag_field { 8.0 * n_pc } else { 0.0 };
        bytes += 2.0 * trials_monitored * cfg.task.max_steps as f64 * MONITOR_SAMPLES_PER_STEP * per_sample;
    }
    let action_steps = max_steps + maps * map_points;
    let mut dt_steps = 0.0;
    if let Some(s) = &cfg.spiking {
        bytes += n_ac * n_ac * BYTES_PER_AC_PAIR;
        let cycle = (cfg.theta.evaluation_ms + cfg.theta.generalisation_ms) / s.dt_ms;
        dt_steps = max_steps * cycle + maps * map_points * cfg.theta.evaluation_ms / s.dt_ms;
    }
    Estimate { n_pc, n_ac, bytes, action_steps, dt_steps, file_bytes: None }
}

/// Memory this process may use (bytes): `MemAvailable` of `/proc/meminfo`, else `MemTotal`,
/// else [`FALLBACK_MEMORY_BYTES`].
pub fn available_memory_bytes() -> f64 {
    let Ok(text) = std::fs::read_to_string("/proc/meminfo") else {
        return FALLBACK_MEMORY_BYTES;
    };
    let field = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kib| kib.parse::<f64>().ok())
            .map(|kib| kib * 1024.0)
    };
    field("MemAvailable:").or_else(|| field("MemTotal:")).unwrap_or(FALLBACK_MEMORY_BYTES)
}

fn gib(bytes: f64) -> String {
    format!("{:.3} GiB", bytes / (1024.0 * 1024.0 * 1024.0))
}

/// Refuse a network of `n_pc` × `n_ac` cells simulated for `dt_steps` integration steps
/// (`spikenav bench --scale K --seconds S`) that would not fit in memory or would exceed
/// [`MAX_CELL_UPDATES`]; `drivers` names the flags that set the sizes.
pub fn check_network(n_pc: f64, n_ac: f64, dt_steps: f64, drivers: &str) -> Result<(), ConfigError> {
    let bytes = BYTES_FIXED + n_pc * n_ac * BYTES_PER_SYNAPSE + n_ac * n_ac * BYTES_PER_AC_PAIR;
    let memory = available_memory_bytes();
    if bytes > memory {
        return Err(ConfigError::out_of_range(
            "estimated memory",
            &gib(bytes),
            &format!(
                "≤ the {} this machine has available (/proc/meminfo); {drivers} give {} × {} cells",
                gib(memory),
                fmt_num(n_pc),
                fmt_num(n_ac)
            ),
        ));
    }
    let updates = dt_steps * n_ac;
    if updates > MAX_CELL_UPDATES {
        return Err(ConfigError::out_of_range(
            "estimated LIF cell updates",
            &format!("{updates:.3e}"),
            &format!("≤ {MAX_CELL_UPDATES:.0e} (about three hours of one core); driven by {drivers}"),
        ));
    }
    Ok(())
}

/// Ceiling on the trace lab's synapse samples (synapses × record grid points × variants ×
/// swept values, `spikenav protocol`), about ten minutes of one core.
pub const MAX_LAB_SAMPLES: f64 = 1e10;

/// Refuse a protocol run (`spikenav protocol`) whose traces would not fit in memory or whose
/// samples exceed [`MAX_LAB_SAMPLES`]: `runs` resolved protocols (variants × swept values),
/// each recording `grid` points of 2 + n_pre + n_post + 3·n_pre·n_post values (t, D, x, y, e, c,
/// w), held once by the results and once more while the output file is written.
pub fn check_protocol(runs: usize, grid: f64, n_pre: usize, n_post: usize, drivers: &str) -> Result<f64, ConfigError> {
    let synapses = (n_pre * n_post) as f64;
    let values = runs as f64 * grid * (2.0 + (n_pre + n_post) as f64 + 3.0 * synapses);
    let bytes = BYTES_FIXED + 2.0 * 8.0 * values;
    let memory = available_memory_bytes();
    if bytes > memory {
        return Err(ConfigError::out_of_range(
            "estimated memory",
            &gib(bytes),
            &format!("≤ the {} this machine has available (/proc/meminfo); driven by {drivers}", gib(memory)),
        ));
    }
    let samples = runs as f64 * grid * synapses;
    if samples > MAX_LAB_SAMPLES {
        return Err(ConfigError::out_of_range(
            "estimated synapse samples",
            &format!("{samples:.3e}"),
            &format!("≤ {MAX_LAB_SAMPLES:.0e} (about ten minutes of one core); driven by {drivers}"),
        ));
    }
    Ok(bytes)
}

/// Refuse estimate `e` when `concurrent` runs of it at once would exceed `memory_bytes`, or its
/// synapse updates (action steps × synapses) [`MAX_SYNAPSE_UPDATES`]; `drivers` names the
/// parameters that set the sizes. The one form of these two refusals for every model kind.
fn check_memory_and_updates(
    e: &Estimate,
    concurrent: usize,
    memory_bytes: f64,
    drivers: &str,
) -> Result<(), ConfigError> {
    let total = e.bytes * concurrent.max(1) as f64;
    if total > memory_bytes {
        let jobs = if concurrent > 1 { format!(" × {concurrent} runs at once (--jobs)") } else { String::new() };
        return Err(ConfigError::out_of_range(
            "estimated memory",
            &format!("{}{jobs}", gib(e.bytes)),
            &format!(
                "≤ the {} this machine has available (/proc/meminfo); it is driven by {drivers}",
                gib(memory_bytes)
            ),
        ));
    }
    let updates = e.action_steps * e.synapses();
    if updates > MAX_SYNAPSE_UPDATES {
        return Err(ConfigError::out_of_range(
            "estimated synapse updates",
            &format!("{updates:.3e}"),
            &format!("≤ {MAX_SYNAPSE_UPDATES:.0e} per run (about three hours of one core); driven by {drivers}"),
        ));
    }
    Ok(())
}

/// Refuse `cfg` when `concurrent` runs of it at once (an experiment's parallel jobs) would
/// exceed the machine's available memory, or one run would exceed a work ceiling. The error
/// gives the estimate and the parameters that drive it.
pub fn check(cfg: &ModelConfig, trials: usize, shadow: bool, concurrent: usize) -> Result<Estimate, ConfigError> {
    check_against(cfg, trials, shadow, concurrent, available_memory_bytes())
}

/// [`check`] against a given memory size (bytes).
pub fn check_against(
    cfg: &ModelConfig,
    trials: usize,
    shadow: bool,
    concurrent: usize,
    memory_bytes: f64,
) -> Result<Estimate, ConfigError> {
    if let Some(b) = &cfg.brzosko {
        let c = super::brzosko_budget::cost(cfg, b, trials);
        let e = Estimate {
            n_pc: c.n_pc,
            n_ac: c.n_ac,
            bytes: BYTES_FIXED + c.bytes,
            action_steps: c.steps,
            dt_steps: c.steps,
            file_bytes: Some(c.file_bytes),
        };
        check_memory_and_updates(&e, concurrent, memory_bytes, &super::brzosko_budget::drivers(cfg, b, trials, &c))?;
        return Ok(e);
    }
    let e = estimate(cfg, trials, shadow);
    let p = &cfg.place_cells;
    let cells = format!(
        "place_cells.n_per_side = {} (N_PC = {:.3e}), action_cells.n_ac = {} ({:.3e} synapses)",
        p.n_per_side,
        e.n_pc,
        cfg.action_cells.n_ac,
        e.synapses()
    );
    let steps = format!(
        "trials = {trials} × task.max_steps = {} (worst case, every trial censored), navigation_map.n_per_side = {} \
         × {} maps",
        cfg.task.max_steps,
        cfg.navigation_map.n_per_side,
        cfg.recording.map_trials.iter().filter(|&&k| k <= trials).count() + 1
    );
    let steps = match &cfg.recording.synapses {
        Some(m) => format!(
            "{steps}; synapse monitors ({} pairs + strongest:{}{}, {} trials)",
            m.pairs.len(),
            m.strongest,
            if m.tag_field { " + field" } else { "" },
            if m.trials.is_empty() { "all".to_string() } else { format!("{:?}", m.trials) }
        ),
        None => steps,
    };
    check_memory_and_updates(&e, concurrent, memory_bytes, &format!("{cells}; {steps}"))?;
    if let Some(s) = &cfg.spiking {
        // Integration steps of every cell, plus the events of the background Poisson trains
        // (an excitatory and an inhibitory one per cell) over the simulated time.
        let sim_s = e.dt_steps * s.dt_ms / 1000.0;
        let cell_updates = e.dt_steps * e.n_ac + 2.0 * e.n_ac * s.background_rate_hz * sim_s;
        if cell_updates > MAX_CELL_UPDATES {
            return Err(ConfigError::out_of_range(
                "estimated LIF cell updates",
                &format!("{cell_updates:.3e} ({:.3e} integration steps)", e.dt_steps),
                &format!(
                    "≤ {MAX_CELL_UPDATES:.0e} per run (about three hours of one core); driven by theta.evaluation_ms = \
                     {} + theta.generalisation_ms = {} per action step at spiking.dt_ms = {}, action_cells.n_ac = {}, \
                     spiking.background_rate_hz = {}; {steps}",
                    n(cfg.theta.evaluation_ms),
                    n(cfg.theta.generalisation_ms),
                    n(s.dt_ms),
                    cfg.action_cells.n_ac,
                    n(s.background_rate_hz)
                ),
            ));
        }
    }
    Ok(e)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A shipped model file with `overrides` (also used by `disk`'s tests).
    pub(in crate::config) fn model(file: &str, overrides: &[&str]) -> ModelConfig {
        let text = std::fs::read_to_string(format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        ModelConfig::from_toml_str(&text, &overrides.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn shipped_models_fit_with_room_to_spare() {
        for file in ["rate.toml", "spiking.toml"] {
            let e = check_against(&model(file, &[]), 50, true, 2, 1024.0 * 1024.0 * 1024.0).unwrap();
            assert!(e.bytes < 128.0 * 1024.0 * 1024.0, "{file}: {e:?}");
        }
    }

    #[test]
    fn each_driver_is_named_when_refused() {
        for (file, set, trials, needles) in [
            ("rate.toml", "action_cells.n_ac=1000000000", 1, &["memory", "action_cells.n_ac = 1000000000"][..]),
            ("rate.toml", "place_cells.n_per_side=1000000000000", 1, &["memory", "place_cells.n_per_side"][..]),
            ("rate.toml", "task.max_steps=4000000000", 1, &["memory", "task.max_steps"][..]),
            ("rate.toml", "navigation_map.n_per_side=100000000", 1, &["memory", "navigation_map.n_per_side"][..]),
            (
                "rate.toml",
                "task.max_steps=100000 action_cells.n_ac=7200",
                100,
                &["synapse updates", "trials = 100"][..],
            ),
            ("spiking.toml", "theta.evaluation_ms=1e300", 1, &["LIF cell updates", "theta.evaluation_ms"][..]),
            ("spiking.toml", "theta.generalisation_ms=1e12", 1, &["LIF cell updates", "generalisation_ms"][..]),
        ] {
            let cfg = model(file, &set.split(' ').collect::<Vec<_>>());
            let e = check_against(&cfg, trials, false, 1, 16.0 * 1024.0 * 1024.0 * 1024.0).unwrap_err().to_string();
            for n in needles {
                assert!(e.contains(n), "{set}: `{n}` not in {e}");
            }
        }
    }

    #[test]
    fn synapse_monitors_count_in_the_memory() {
        let mut cfg = model("spiking.toml", &[]);
        let without = estimate(&cfg, 50, false).bytes;
        let m =
            crate::config::synapses::SynapseMonitorConfig { strongest: 28800, tag_field: true, ..Default::default() };
        cfg.recording.synapses = Some(m);
        let with = estimate(&cfg, 50, false).bytes;
        // 50 trials × max_steps × 3 boundaries × (tag + weight of 28800 pairs + 400 field values).
        let per_sample = BYTES_PER_MONITOR_SAMPLE + 16.0 * 28800.0 + 8.0 * 400.0;
        let expected = 2.0 * 50.0 * cfg.task.max_steps as f64 * 3.0 * per_sample;
        assert!(((with - without) / expected - 1.0).abs() < 1e-12, "{with} - {without} vs {expected}");
        let e = check_against(&cfg, 50, false, 1, 16.0 * 1024.0 * 1024.0 * 1024.0).unwrap_err().to_string();
        assert!(e.contains("synapse monitors (0 pairs + strongest:28800 + field, all trials)"), "{e}");
    }

    #[test]
    fn parallel_jobs_multiply_the_memory() {
        let cfg = model("rate.toml", &[]);
        let one = estimate(&cfg, 50, false).bytes;
        assert!(check_against(&cfg, 50, false, 4, one * 3.5).is_err());
        assert!(check_against(&cfg, 50, false, 3, one * 3.5).is_ok());
    }
}
