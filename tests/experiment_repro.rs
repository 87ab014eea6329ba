//! The summary does not depend on how the plan was executed: one job, two jobs, or shards
//! (by `--shard` and by SLURM's array variables) merged afterwards give identical datasets.

mod common;
use common::*;
use std::path::Path;

#[test]
fn jobs_and_shards_give_identical_summaries() {
    let dir = scratch("repro");
    let exp = small_experiment(&dir, 2, 4);
    let (one, two, sharded) = (dir.join("jobs1"), dir.join("jobs2"), dir.join("shards"));
    run_ok(&["experiment", s(&exp), "--out", s(&one), "--jobs", "1"]);
    run_ok(&["experiment", s(&exp), "--out", s(&two), "--jobs", "2"]);

    // Three shards into one folder: two by --shard, one by SLURM's variables.
    run_ok(&["experiment", s(&exp), "--out", s(&sharded), "--jobs", "1", "--shard", "0/3"]);
    assert!(!sharded.join("summary.h5").exists(), "a shard must not write the summary");
    let early = spikenav().args(["merge", s(&sharded)]).output().unwrap();
    assert!(!early.status.success(), "merge with missing shards must fail");
    assert!(stderr(&early).contains("missing"), "{}", stderr(&early));
    run_ok(&["experiment", s(&exp), "--out", s(&sharded), "--jobs", "2", "--shard", "2/3"]);
    let slurm = spikenav()
        .args(["experiment", s(&exp), "--out", s(&sharded), "--jobs", "1"])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .output()
        .unwrap();
    assert!(slurm.status.success(), "{}", stderr(&slurm));
    assert!(stdout(&slurm).contains("shard 1/3"), "{}", stdout(&slurm));
    run_ok(&["merge", s(&sharded)]);

    let runs = std::fs::read_dir(sharded.join("runs")).unwrap().count();
    assert_eq!(runs, 2 * 2 * 2, "every run of the plan once");
    assert_same_summary(&one.join("summary.h5"), &two.join("summary.h5"));
    assert_same_summary(&one.join("summary.h5"), &sharded.join("summary.h5"));
    let cmp = run_ok(&["compare-summaries", s(&one.join("summary.h5")), s(&sharded.join("summary.h5"))]);
    assert!(stdout(&cmp).contains("identical"));

    // The comparison itself is not vacuous: a different experiment gives a different summary.
    let other = dir.join("other");
    run_ok(&["experiment", s(&exp), "--out", s(&other), "--jobs", "2", "--trials", "3"]);
    assert!(!spikenav::experiment::compare::compare_files(&one.join("summary.h5"), &other.join("summary.h5"))
        .unwrap()
        .is_empty());
    let differ = spikenav()
        .args(["compare-summaries", s(&one.join("summary.h5")), s(&other.join("summary.h5"))])
        .output()
        .unwrap();
    assert!(!differ.status.success(), "compare-summaries must fail on different summaries");
}

#[test]
fn replicates_are_paired_across_models_and_points() {
    use spikenav::experiment::config::CliOverrides;
    use spikenav::experiment::{Experiment, Plan};
    let dir = scratch("paired");
    let exp = Experiment::load(&small_experiment(&dir, 3, 2), &CliOverrides::default()).unwrap();
    let plan = Plan::new(exp).unwrap();
    assert_eq!(plan.runs.len(), 2 * 2 * 3);
    for (i, r) in plan.runs.iter().enumerate() {
        assert_eq!(r.index, i);
        assert_eq!(r.run_id.run_index, r.replicate as u64, "replicate r runs with RunId(seed, r)");
        assert_eq!(r.run_id.seed, 7);
    }
    // Order: model, then point, then replicate (the last fastest).
    let order: Vec<(usize, usize, usize)> = plan.runs.iter().map(|r| (r.model, r.point, r.replicate)).collect();
    let mut sorted = order.clone();
    sorted.sort();
    assert_eq!(order, sorted);
    let cfg = plan.config(&plan.runs[plan.runs.len() - 1]).unwrap();
    assert_eq!(cfg.learning.eta, 0.05);
    assert_eq!(cfg.learning.tau_c_ms, 448.142);
    assert_eq!(cfg.task.max_steps, 500);
    assert_eq!(cfg.recording.map_trials, vec![2]);
    assert_eq!(cfg.recording.spike_trials, vec![1]);
}

/// An experiment's model entry with `shadow = true` builds the same shadow pair as
/// `spikenav run --shadow` (one builder, `simulation::build_agent`): the run files are identical
/// dataset by dataset, `/shadow/*` included. Without the flag the experiment's file has no
/// `/shadow` group, so the comparison is not vacuous.
#[test]
fn experiment_shadow_runs_equal_run_shadow() {
    let dir = scratch("shadow_exp");
    let m = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/spiking.toml").display().to_string();
    let exp = dir.join("shadow.toml");
    let text = format!(
        "models = [{{ name = \"sp\", path = \"{m}\", shadow = true }}, {{ name = \"plain\", path = \"{m}\" }}]\n\
         seed = 11\nseeds = 1\ntrials = 2\n[set]\ntask.max_steps = 60\n"
    );
    std::fs::write(&exp, text).unwrap();
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let single = dir.join("single.h5");
    run_ok(&[
        "run",
        &m,
        "--seed",
        "11",
        "--run-index",
        "0",
        "--trials",
        "2",
        "--shadow",
        "--set",
        "task.max_steps=60",
        "--out",
        s(&single),
    ]);
    let shadow_run = out.join("runs/sp_p000_s000.h5");
    // An experiment's run file adds the digest of its folder's experiment.toml (and so its
    // /@attribute_digests differs; every attribute it digests is compared one by one).
    let ignore = spikenav::experiment::compare::Ignore {
        always: &["experiment_digest", "attribute_digests"],
        where_a_lacks: &[],
    };
    let diffs = spikenav::experiment::compare::compare_files_except(&single, &shadow_run, &ignore).unwrap();
    assert!(diffs.is_empty(), "experiment shadow run differs from `run --shadow`: {diffs:?}");
    let digest = spikenav::record::RunFileReader::open(&shadow_run).unwrap().experiment_digest().unwrap();
    assert!(digest.is_some_and(|d| d.len() == 16), "the experiment's run file has its experiment_digest");
    let plain = spikenav::experiment::compare::compare_files(&single, &out.join("runs/plain_p000_s000.h5")).unwrap();
    assert!(plain.iter().any(|d| d.contains("shadow")), "the plain run must lack /shadow: {plain:?}");
}
