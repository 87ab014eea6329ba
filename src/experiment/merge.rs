//! Building the summary of an output folder from its run files: after a whole-plan run, and
//! as `spikenav merge DIR` after the shards of a cluster job. The plan comes from the stored
//! `DIR/experiment.toml`, so merge needs neither the experiment file nor the model files.

use super::folder::{check_no_unplanned_files, load_plan, read_result};
use super::plan::{Plan, PlannedRun};
use super::summary::{RunResult, Summary, TuneTable};
use super::tune::{Stage, SELECTION_DIR};
use anyhow::{anyhow, Result};
use std::path::Path;

/// A planned run without a usable run file, and why.
#[derive(Debug, Clone)]
pub struct MissingRun {
    pub run: PlannedRun,
    pub reason: String,
}

/// Read every run file of the plan in plan order; the runs that are missing or unreadable.
pub fn collect(plan: &Plan, dir: &Path) -> (Vec<Option<RunResult>>, Vec<MissingRun>) {
    let mut results = Vec::with_capacity(plan.runs.len());
    let mut missing = Vec::new();
    for run in &plan.runs {
        let r = read_result(plan, run, dir);
        match r {
            Ok(x) => results.push(Some(x)),
            Err(e) => {
                results.push(None);
                missing.push(MissingRun { run: run.clone(), reason: format!("{e:#}") });
            }
        }
    }
    (results, missing)
}

/// Write `dir/summary.h5` from all run files; an error listing the missing runs if any is
/// (a missing, truncated or corrupted file, each named with what is wrong with it), and then
/// a summary already in `dir` is left as it was (the error says so).
pub fn merge<'a>(plan: &'a Plan, dir: &Path) -> Result<Summary<'a>> {
    check_no_unplanned_files(plan, dir)?;
    let (results, missing) = collect(plan, dir);
    if !missing.is_empty() {
        /// How many missing runs the error lists by name.
        const LISTED: usize = 20;
        let mut msg = format!("{} of {} runs are missing or unreadable:\n", missing.len(), plan.runs.len());
        for m in missing.iter().take(LISTED) {
            msg.push_str(&format!("  #{} {}: {}\n", m.run.index, m.run.name, m.reason));
        }
        if missing.len() > LISTED {
            msg.push_str(&format!("  … and {} more\n", missing.len() - LISTED));
        }
        msg.push_str("run the missing shards again (with --resume) before merging");
        // A summary left from an earlier merge is kept (never deleted), and said to be older.
        let old = dir.join(super::summary::SUMMARY_FILE);
        if old.exists() {
            msg.push_str(&format!(
                "\n(no new summary written; {} is kept unchanged from an earlier merge and does not reflect these \
                 run files)",
                old.display()
            ));
        }
        return Err(anyhow!(msg));
    }
    let mut summary = Summary::new(plan, results.into_iter().map(|r| r.expect("no run missing")).collect());
    let tune = plan.experiment.file.tune.as_ref();
    if let Some(t) = tune.filter(|t| t.stage == Some(Stage::Report)) {
        let table = selection_table(&dir.join("..").join(SELECTION_DIR))?;
        anyhow::ensure!(
            table.chosen_factors() == t.chosen_factors,
            "{}: the selection stage beside it chooses other factors than this report stage ran with",
            dir.display()
        );
        summary.tune = Some(table);
    }
    summary.write(dir)?;
    Ok(summary)
}

/// The selection table of a complete selection stage in `dir` (its summary written there too).
pub fn selection_table(dir: &Path) -> Result<TuneTable> {
    let plan = load_plan(dir)?;
    let summary = merge(&plan, dir)?;
    Ok(TuneTable::from_selection(&summary))
}
