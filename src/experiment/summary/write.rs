//! `DIR/summary.h5`: the summary's datasets as the module doc of [`super`] lists them, written
//! under a temporary name and renamed when complete.

use super::{GroupStats, RunResult, Summary, SUMMARY_FILE};
use crate::record::h5::{write_attr, write_file, write_matrix, write_str_attr, write_strings, write_vec};
use crate::stats::CONFIDENCE;
use anyhow::Result;
use hdf5::File;
use std::path::Path;

impl Summary<'_> {
    /// Write `DIR/summary.h5` (as `summary.h5.tmp`, renamed when complete).
    pub fn write(&self, dir: &Path) -> Result<()> {
        // The summary of a locked folder is the command's to write (a merge again replaces it).
        write_file(&dir.join(SUMMARY_FILE), true, |f| self.write_into(f))
    }

    fn write_into(&self, f: &File) -> Result<()> {
        let plan = self.plan;
        let file = &plan.experiment.file;
        write_str_attr(f, "experiment", &plan.experiment.to_toml_string())?;
        crate::record::h5::write_provenance(f)?;
        write_attr(f, "confidence", CONFIDENCE)?;
        write_attr(f, "criterion_window", file.report.criterion_window as u64)?;
        write_attr(f, "criterion_factor", file.report.criterion_factor)?;

        let axes = f.create_group("axes")?;
        let names: Vec<String> = file.axis.iter().map(|a| a.key.clone()).collect();
        write_strings(&axes, "names", &names)?;

        let runs = f.create_group("runs")?;
        let pr = &plan.runs;
        write_vec(&runs, "plan_index", &pr.iter().map(|r| r.index as u64).collect::<Vec<_>>())?;
        write_strings(
            &runs,
            "model",
            &pr.iter().map(|r| plan.experiment.models[r.model].name.clone()).collect::<Vec<_>>(),
        )?;
        let kinds =
            pr.iter().map(|r| plan.config(r).map(|c| c.kind_name().to_string())).collect::<Result<Vec<_>, _>>()?;
        write_strings(&runs, "model_kind", &kinds)?;
        write_vec(&runs, "model_index", &pr.iter().map(|r| r.model as u32).collect::<Vec<_>>())?;
        write_vec(&runs, "point_index", &pr.iter().map(|r| r.point as u32).collect::<Vec<_>>())?;
        write_strings(&runs, "point_label", &pr.iter().map(|r| plan.point_label(r.point)).collect::<Vec<_>>())?;
        write_vec(&runs, "replicate", &pr.iter().map(|r| r.replicate as u32).collect::<Vec<_>>())?;
        write_vec(&runs, "seed", &pr.iter().map(|r| r.run_id.seed).collect::<Vec<_>>())?;
        write_vec(&runs, "run_index", &pr.iter().map(|r| r.run_id.run_index).collect::<Vec<_>>())?;
        if !names.is_empty() {
            let params: Vec<f64> =
                pr.iter().flat_map(|r| plan.points[r.point].iter().map(|(_, v)| numeric(v))).collect();
            // The same values once more, one dataset per swept key (`/runs/param/learning.tau_c_ms`),
            // so a script can ask for a parameter by the name `--set` uses.
            let by_key = runs.create_group("param")?;
            for (k, key) in names.iter().enumerate() {
                write_vec(&by_key, key, &params.iter().skip(k).step_by(names.len()).copied().collect::<Vec<_>>())?;
            }
            write_matrix(&runs, "params", pr.len(), names.len(), &params)?;
        }
        // The calibration each run used (spiking runs; "" for the rate model), and each distinct
        // one once under /calibrations/<hash> (what it was computed from and the bump it measured).
        let cals = pr
            .iter()
            .map(|r| plan.config(r).map(|c| crate::simulation::calibration(&c)))
            .collect::<Result<Vec<_>, _>>()?;
        write_strings(
            &runs,
            "calibration_hash",
            &cals.iter().map(|c| c.as_ref().map_or(String::new(), |c| c.hash.clone())).collect::<Vec<_>>(),
        )?;
        let by_hash = f.create_group("calibrations")?;
        let mut written = std::collections::BTreeSet::new();
        for c in cals.iter().flatten() {
            if written.insert(&c.hash) {
                let g = by_hash.create_group(&c.hash)?;
                write_str_attr(&g, "source", &c.source)?;
                write_str_attr(&g, "inputs", &c.inputs)?;
                write_attr(&g, "dt_ms", c.dt_ms)?;
                write_vec(&g, "bump_per_step", &c.bump_per_step)?;
            }
        }
        let n = file.trials;
        let flat = |g: &dyn Fn(&RunResult) -> Vec<u32>| self.results.iter().flat_map(g).collect::<Vec<u32>>();
        write_matrix(&runs, "latency", pr.len(), n, &flat(&|r| r.latency.clone()))?;
        write_matrix(&runs, "optimal_latency", pr.len(), n, &flat(&|r| r.optimal_latency.clone()))?;
        let cens: Vec<bool> = self.results.iter().flat_map(|r| r.censored.iter().copied()).collect();
        write_matrix(&runs, "censored", pr.len(), n, &cens)?;
        write_vec(&runs, "map_trials", &self.map_trials.iter().map(|&k| k as u32).collect::<Vec<_>>())?;
        if !self.map_trials.is_empty() {
            let errs: Vec<f64> = self
                .results
                .iter()
                .flat_map(|r| {
                    self.map_trials
                        .iter()
                        .map(|&k| r.map_errors_deg.iter().find(|e| e.0 == k).map_or(f64::NAN, |e| e.1))
                })
                .collect();
            write_matrix(&runs, "map_error_deg", pr.len(), self.map_trials.len(), &errs)?;
        }
        write_vec(
            &runs,
            "final_map_error_deg",
            &self.results.iter().map(|r| r.final_map_error_deg).collect::<Vec<_>>(),
        )?;
        write_vec(
            &runs,
            "trials_to_criterion",
            &self.criterion.iter().map(|c| c.map_or(f64::NAN, |k| k as f64)).collect::<Vec<_>>(),
        )?;

        let groups = f.create_group("groups")?;
        let gs = &self.groups;
        write_strings(&groups, "model", &gs.iter().map(|g| g.model.clone()).collect::<Vec<_>>())?;
        write_vec(&groups, "point_index", &gs.iter().map(|g| g.point as u32).collect::<Vec<_>>())?;
        write_strings(&groups, "point_label", &gs.iter().map(|g| plan.point_label(g.point)).collect::<Vec<_>>())?;
        write_vec(&groups, "n_runs", &gs.iter().map(|g| g.runs.len() as u32).collect::<Vec<_>>())?;
        let b = self.blocks.len();
        write_matrix(
            &groups,
            "blocks",
            b,
            2,
            &self.blocks.iter().flat_map(|x| [x[0] as u32, x[1] as u32]).collect::<Vec<_>>(),
        )?;
        let per_block =
            |f: &dyn Fn(&GroupStats) -> &Vec<f64>| gs.iter().flat_map(|g| f(g).clone()).collect::<Vec<f64>>();
        write_matrix(&groups, "mean_latency", gs.len(), b, &per_block(&|g| &g.mean_latency))?;
        write_matrix(&groups, "ci95_latency", gs.len(), b, &per_block(&|g| &g.ci_latency))?;
        write_matrix(&groups, "mean_optimal_latency", gs.len(), b, &per_block(&|g| &g.mean_optimal))?;
        let scalar = |f: &dyn Fn(&GroupStats) -> f64| gs.iter().map(f).collect::<Vec<f64>>();
        write_vec(&groups, "censored_fraction", &scalar(&|g| g.censored_fraction))?;
        write_vec(&groups, "criterion_mean", &scalar(&|g| g.criterion_mean))?;
        write_vec(&groups, "criterion_ci95", &scalar(&|g| g.criterion_ci))?;
        write_vec(&groups, "criterion_reached", &gs.iter().map(|g| g.criterion_reached as u32).collect::<Vec<_>>())?;
        write_vec(&groups, "final_map_error_mean", &scalar(&|g| g.map_error_mean))?;
        write_vec(&groups, "final_map_error_ci95", &scalar(&|g| g.map_error_ci))?;
        self.write_driven(&runs, &groups)?;
        if let Some(t) = &file.tune {
            write_vec(&groups, "diverged", &gs.iter().map(|g| g.diverged as u32).collect::<Vec<_>>())?;
            let div_trial = |r: &RunResult| r.diverged_in_trial.map_or(0, |k| k as u32);
            write_vec(&runs, "diverged_in_trial", &self.results.iter().map(div_trial).collect::<Vec<_>>())?;
            write_vec(&groups, "tuned_value", &scalar(&|g| self.tuned_value(g).unwrap_or(f64::NAN)))?;
            if t.stage == Some(crate::experiment::tune::Stage::Selection) {
                let factor = |g: &GroupStats| g.candidate.map_or(f64::NAN, |k| t.factors[k]);
                write_vec(&groups, "tune_factor", &scalar(&factor))?;
            }
        }
        if let Some(t) = &self.tune {
            let g = f.create_group("tune")?;
            write_str_attr(&g, "key", &t.key)?;
            write_vec(&g, "factors", &t.factors)?;
            write_attr(&g, "selection_seeds", t.selection_seeds as u64)?;
            write_attr(&g, "selection_first_run_index", t.selection_first_run_index)?;
            write_attr(&g, "switch_margin_se", t.switch_margin_se)?;
            write_vec(&g, "chosen_index", &t.chosen.iter().map(|&k| k as u32).collect::<Vec<_>>())?;
            write_vec(&g, "chosen_factor", &t.chosen_factors())?;
            let chosen_value: Vec<f64> = t.chosen.iter().zip(&t.value).map(|(&k, v)| v[k]).collect();
            write_vec(&g, "chosen_value", &chosen_value)?;
            let (n, k) = (t.chosen.len(), t.factors.len());
            let flat = |x: &[Vec<f64>]| x.iter().flatten().copied().collect::<Vec<f64>>();
            write_matrix(&g, "selection_value", n, k, &flat(&t.value))?;
            write_matrix(&g, "selection_criterion_mean", n, k, &flat(&t.mean))?;
            write_matrix(&g, "selection_criterion_ci95", n, k, &flat(&t.ci))?;
            let reached: Vec<u32> = t.reached.iter().flatten().map(|&r| r as u32).collect();
            write_matrix(&g, "selection_reached", n, k, &reached)?;
            let diverged: Vec<u32> = t.diverged.iter().flatten().map(|&d| d as u32).collect();
            write_matrix(&g, "selection_diverged", n, k, &diverged)?;
        }
        Ok(())
    }
}

impl Summary<'_> {
    /// The measures of a model that moves itself ([`super::driven`]), when the experiment has
    /// one: `/runs/{time_to_goal_ms, old_goal_first_ms, goal_index}` (runs × trials; NaN for a
    /// run of the 2003 model's kinds) and per measure `/groups/<measure>`, `<measure>_ci95`
    /// and `<measure>_n` (groups × blocks; NaN and 0 for a group of the 2003 model's kinds).
    fn write_driven(&self, runs: &hdf5::Group, groups: &hdf5::Group) -> Result<()> {
        if self.groups.iter().all(|g| g.driven.is_none()) {
            return Ok(());
        }
        let (n, t) = (self.results.len(), self.plan.experiment.file.trials);
        let nan = vec![f64::NAN; t];
        for (name, col) in [
            ("time_to_goal_ms", (|d: &super::DrivenRun| &d.time_to_goal_ms) as fn(&super::DrivenRun) -> &Vec<f64>),
            ("old_goal_first_ms", |d| &d.old_goal_first_ms),
            ("goal_index", |d| &d.goal_index),
        ] {
            let flat: Vec<f64> =
                self.results.iter().flat_map(|r| r.driven.as_ref().map_or(&nan, col).iter().copied()).collect();
            write_matrix(runs, name, n, t, &flat)?;
        }
        let b = self.blocks.len();
        let gs = &self.groups;
        for (k, (name, _)) in super::driven::MEASURES.iter().enumerate() {
            let per = |f: &dyn Fn(&super::DrivenGroup) -> Vec<f64>| -> Vec<f64> {
                gs.iter().flat_map(|g| g.driven.as_ref().map_or(vec![f64::NAN; b], f)).collect()
            };
            write_matrix(groups, name, gs.len(), b, &per(&|d| d.mean[k].clone()))?;
            write_matrix(groups, &format!("{name}_ci95"), gs.len(), b, &per(&|d| d.ci[k].clone()))?;
            let counts: Vec<u32> = gs
                .iter()
                .flat_map(|g| g.driven.as_ref().map_or(vec![0; b], |d| d.n[k].iter().map(|&x| x as u32).collect()))
                .collect();
            write_matrix(groups, &format!("{name}_n"), gs.len(), b, &counts)?;
        }
        Ok(())
    }
}

/// A parameter value as a number for `/runs/params` (booleans 0/1, strings NaN — their
/// labels are in `point_label`).
fn numeric(v: &toml::Value) -> f64 {
    match v {
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Float(x) => *x,
        toml::Value::Boolean(b) => f64::from(u8::from(*b)),
        _ => f64::NAN,
    }
}
