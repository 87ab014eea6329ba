//! Experiments (docs/model.md §5): an experiment file names models, parameter axes, replicates and
//! trials; [`plan`] turns it into an ordered list of runs, [`runner`] runs (a shard of) them in
//! parallel into one run file each in its output [`folder`] (layout, locks, the check that a
//! file belongs to the plan), [`summary`] reduces the run files in plan order, and
//! [`merge`] does that for the shards of a cluster job. [`compare`] checks two summaries
//! dataset by dataset. [`tune`] chooses a model value (η) per cell on selection seeds, where a candidate that
//! diverges counts as not reached ([`diverged`]).

pub mod compare;
pub mod config;
pub mod diverged;
pub mod folder;
pub mod grow;
pub mod inline;
pub mod merge;
pub mod plan;
pub mod runner;
pub mod summary;
pub mod tune;

pub use config::Experiment;
pub use folder::DirLock;
pub use plan::{Plan, PlannedRun, Shard};
pub use runner::{run_in_memory, run_plan, run_plan_locked, simulate, MemoryRun, PlanProgress, RunOptions, RunReport};
