//! `spikenav bench --closed-loop [--baseline BIN]`: the closed-loop workload
//! ([`crate::bench::closed_loop`]) and, with `--baseline`, the same seeds run by this binary and
//! another one side by side, as `spikenav run` runs them.

use crate::bench::closed_loop::{self, ClosedLoopConfig};
use crate::config::ModelConfig;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What `spikenav bench` hands over for `--closed-loop` (its own arguments, so that this file
/// does not import the one that calls it).
pub struct ClosedLoopArgs<'a> {
    pub seeds: &'a [u64],
    pub trials: usize,
    pub json: bool,
    /// The model file given with `--model` (the built-in copy is written out for the baseline
    /// when none was).
    pub model: Option<&'a Path>,
    pub set: &'a [String],
    pub baseline: Option<&'a Path>,
}

pub fn run(a: &ClosedLoopArgs, model: &ModelConfig) -> Result<()> {
    let cfg = ClosedLoopConfig { seeds: a.seeds.to_vec(), trials: a.trials };
    let r = closed_loop::run(&cfg, model)?;
    let side_by_side = match a.baseline {
        Some(bin) => Some(side_by_side(a, bin)?),
        None => None,
    };
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        if let Some(s) = &side_by_side {
            v["side_by_side"] = serde_json::to_value(s)?;
        }
        println!("{v}");
        return Ok(());
    }
    let o = &r.ops;
    println!(
        "spikenav bench --closed-loop: {} × {} trials (seeds {}), in memory (no HDF5)",
        super::table::plural(r.runs.len(), "run"),
        r.trials,
        seeds_text(&cfg.seeds)
    );
    println!(
        "  calibration         {:.3} s wall, {:.3} s CPU (once per process)",
        r.calibration_wall_s, r.calibration_cpu_s
    );
    println!("  simulated           {:.1} s learning loop + {:.1} s map evaluations", r.loop_sim_s, r.map_sim_s);
    println!("  wall / CPU time     {:.3} s / {:.3} s", r.wall_s, r.cpu_s);
    println!("  sim s per wall s    {:.0}", r.sim_s_per_wall_s);
    println!("  sim s per CPU s     {:.0}", r.sim_s_per_cpu_s);
    println!(
        "  operations          {} LIF updates (+{} in maps), {} PC→AC (+{}) and {} ring PSP deliveries, \
         {} background events (+{}), {} tag updates, {} dopamine weight updates, {} read-outs (+{})",
        o.lif_updates,
        o.map_lif_updates,
        o.pc_psp_deliveries,
        o.map_pc_psp_deliveries,
        o.lateral_psp_deliveries,
        o.background_events,
        o.map_background_events,
        o.tag_updates,
        o.dopamine_weight_updates,
        o.readouts,
        o.map_readouts
    );
    if let Some(s) = side_by_side {
        println!(
            "side by side, `BIN run MODEL --seed S --trials {}` (CPU s of each process, user + system):",
            a.trials
        );
        println!("  seed  simulated s  {:>12}  {:>12}  ratio", "baseline", "this");
        for p in &s.pairs {
            println!(
                "  {:>4}  {:>11.1}  {:>12.3}  {:>12.3}  {:.2}",
                p.seed,
                p.sim_s,
                p.baseline_cpu_s,
                p.this_cpu_s,
                p.baseline_cpu_s / p.this_cpu_s
            );
        }
        println!(
            "  total: baseline {:.0}, this {:.0} sim s per CPU s; this binary is {:.2}× the baseline's throughput",
            s.baseline_sim_s_per_cpu_s, s.this_sim_s_per_cpu_s, s.ratio
        );
        if !s.same_simulated_time {
            println!("  note: the two binaries simulated different times on some seed (their runs differ)");
        }
    }
    Ok(())
}

fn seeds_text(seeds: &[u64]) -> String {
    seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",")
}

/// One seed run by both binaries.
#[derive(Debug, serde::Serialize)]
struct Pair {
    seed: u64,
    /// All simulated time as this binary's `run` printed it (s).
    sim_s: f64,
    baseline_sim_s: f64,
    baseline_cpu_s: f64,
    this_cpu_s: f64,
}

#[derive(Debug, serde::Serialize)]
struct SideBySide {
    baseline: PathBuf,
    pairs: Vec<Pair>,
    baseline_sim_s_per_cpu_s: f64,
    this_sim_s_per_cpu_s: f64,
    /// Throughput of this binary over the baseline's (sim s per CPU s).
    ratio: f64,
    same_simulated_time: bool,
}

/// Run every seed with both binaries, alternating which goes first so that a change in the
/// machine's load falls on both alike.
fn side_by_side(a: &ClosedLoopArgs, baseline: &Path) -> Result<SideBySide> {
    anyhow::ensure!(baseline.is_file(), "--baseline {}: no such file", baseline.display());
    let this = std::env::current_exe().context("finding this binary")?;
    let scratch = std::env::temp_dir().join(format!("spikenav-bench-closed-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    let model_path = match a.model {
        Some(p) => p.to_path_buf(),
        None => {
            let p = scratch.join("spiking.toml");
            std::fs::write(&p, crate::bench::DEFAULT_MODEL)?;
            p
        }
    };
    let result = (|| {
        let mut pairs = Vec::new();
        for (k, &seed) in a.seeds.iter().enumerate() {
            let one = |bin: &Path, tag: &str| timed_run(bin, &model_path, a.set, seed, a.trials, &scratch.join(tag));
            let ((b_sim, b_cpu), (t_sim, t_cpu)) = if k % 2 == 0 {
                let b = one(baseline, "baseline.h5")?;
                (b, one(&this, "this.h5")?)
            } else {
                let t = one(&this, "this.h5")?;
                (one(baseline, "baseline.h5")?, t)
            };
            pairs.push(Pair { seed, sim_s: t_sim, baseline_sim_s: b_sim, baseline_cpu_s: b_cpu, this_cpu_s: t_cpu });
        }
        let sum = |f: fn(&Pair) -> f64| pairs.iter().map(f).sum::<f64>();
        let b = sum(|p| p.baseline_sim_s) / sum(|p| p.baseline_cpu_s);
        let t = sum(|p| p.sim_s) / sum(|p| p.this_cpu_s);
        let same = pairs.iter().all(|p| (p.sim_s - p.baseline_sim_s).abs() < 1e-9);
        Ok(SideBySide {
            baseline: baseline.to_path_buf(),
            pairs,
            baseline_sim_s_per_cpu_s: b,
            this_sim_s_per_cpu_s: t,
            ratio: t / b,
            same_simulated_time: same,
        })
    })();
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

/// CPU time (user + system) of every child process waited for so far (s).
fn children_cpu_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is handed; zeroed is a valid rusage.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// `bin run MODEL --seed S --trials N --out OUT --force`: (all simulated time it printed, its CPU s).
fn timed_run(bin: &Path, model: &Path, set: &[String], seed: u64, trials: usize, out: &Path) -> Result<(f64, f64)> {
    let mut cmd = Command::new(bin);
    cmd.arg("run").arg(model).args(["--seed", &seed.to_string(), "--trials", &trials.to_string()]);
    cmd.arg("--out").arg(out).arg("--force");
    for s in set {
        cmd.args(["--set", s]);
    }
    let before = children_cpu_s();
    let output = cmd.output().with_context(|| format!("running {}", bin.display()))?;
    let cpu = children_cpu_s() - before;
    anyhow::ensure!(
        output.status.success(),
        "{} run failed ({}): {}",
        bin.display(),
        output.status,
        String::from_utf8_lossy(&output.stderr).trim()
    );
    let text = String::from_utf8_lossy(&output.stdout);
    let sim = simulated_s(&text).with_context(|| format!("{} run printed no 'simulated … s' line", bin.display()))?;
    Ok((sim, cpu))
}

/// All simulated time from `spikenav run`'s line "simulated X s (… theta cycles) + Y s of map
/// evaluations …".
fn simulated_s(text: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with("simulated "))?;
    let num = |s: &str| s.split_whitespace().next()?.parse::<f64>().ok();
    let loop_s = num(line.strip_prefix("simulated ")?)?;
    let map_s = line.split(" + ").nth(1).and_then(num).unwrap_or(0.0);
    Some(loop_s + map_s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_the_simulated_time_of_a_run() {
        let line =
            "simulated 103.2 s (1032 theta cycles) + 15.6 s of map evaluations (4 maps × 78 points): 184× real time";
        assert_eq!(super::simulated_s(&format!("final map error: 21.6°\n{line}\n")), Some(103.2 + 15.6));
        assert_eq!(super::simulated_s("nothing"), None);
    }
}
