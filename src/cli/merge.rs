//! `spikenav merge DIR`: the summary of a sharded experiment from all its run files, and
//! (hidden) `spikenav compare-summaries A B` used by the reproducibility checks.

use crate::experiment::compare::{compare_files_except, Ignore};
use crate::experiment::folder::load_plan;
use crate::experiment::merge::merge;
use anyhow::{bail, Result};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output folder of `spikenav experiment` (holds experiment.toml and runs/).
    pub dir: PathBuf,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Leave out attributes, groups and datasets of these names (comma-separated), in both
    /// files, wherever they stand.
    #[arg(long, value_delimiter = ',', value_name = "NAME,…")]
    pub ignore: Vec<String>,
    /// Leave out these names (comma-separated) only where A lacks them: what a newer revision
    /// (B) writes that an older one (A) did not is passed over, and compared where A has it.
    #[arg(long, value_delimiter = ',', value_name = "NAME,…")]
    pub ignore_where_a_lacks: Vec<String>,
    /// Leave out the provenance attributes, which name the build rather than the results:
    /// `spikenav_version`, `git_revision` and `attribute_digests` (whose lines hash them). Two
    /// builds' files of the same run then compare equal.
    #[arg(long)]
    pub ignore_provenance: bool,
}

/// The attributes `--ignore-provenance` leaves out.
const PROVENANCE: [&str; 3] = ["spikenav_version", "git_revision", "attribute_digests"];

pub fn run(a: MergeArgs) -> Result<()> {
    let plan = load_plan(&a.dir)?;
    let _lock = crate::experiment::DirLock::acquire(&a.dir, crate::experiment::Shard::ALL)?;
    let summary = merge(&plan, &a.dir)?;
    print!("{}", summary.table());
    println!("wrote {}", a.dir.join(crate::experiment::summary::SUMMARY_FILE).display());
    Ok(())
}

/// Exit non-zero (through the error) when the two files differ in any dataset or attribute.
pub fn compare(a: CompareArgs) -> Result<()> {
    let mut always: Vec<&str> = a.ignore.iter().map(String::as_str).collect();
    if a.ignore_provenance {
        always.extend(PROVENANCE);
    }
    let where_a_lacks: Vec<&str> = a.ignore_where_a_lacks.iter().map(String::as_str).collect();
    let diffs = compare_files_except(&a.a, &a.b, &Ignore { always: &always, where_a_lacks: &where_a_lacks })?;
    if diffs.is_empty() {
        println!("{} and {} hold identical datasets", a.a.display(), a.b.display());
        return Ok(());
    }
    for d in &diffs {
        eprintln!("{d}");
    }
    bail!("{} differences between {} and {}", diffs.len(), a.a.display(), a.b.display())
}
