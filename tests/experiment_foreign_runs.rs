//! merge and `--resume` check that a file under a planned name is the run the plan expects:
//! a valid, undamaged run file of another model, seed, run index or trial count put under
//! the name of run `rate_p001_s001` is refused by `merge` (naming the file and what differs;
//! the summary already there kept) and redone by `--resume`, which then gives the summary of
//! the untouched experiment. The fixture files are made by `spikenav run` on the planned
//! model's own text, so each differs from the planned run in the one thing named; the same
//! command with the planned seed, run index and trials gives a file both accept (the control).

mod common;

use common::*;
use spikenav::record::RunFileReader;
use std::path::Path;

/// The planned run's name, its seed and run index (seed 7, replicate 1) and the plan's trials.
const VICTIM: &str = "runs/rate_p001_s001.h5";
const SEED: &str = "7";
const RUN_INDEX: &str = "1";
const TRIALS: &str = "5";

/// A run file of the victim's model text with `args` (seed, run index, trials, overrides).
fn foreign_run(dir: &Path, out: &Path, name: &str, args: &[&str]) -> std::path::PathBuf {
    let model = dir.join("victim_model.toml");
    std::fs::write(&model, RunFileReader::open(&out.join(VICTIM)).unwrap().model_text().unwrap()).unwrap();
    let path = dir.join(format!("{name}.h5"));
    let mut all = vec!["run", s(&model), "--out", s(&path)];
    all.extend_from_slice(args);
    run_ok(&all);
    path
}

#[test]
fn a_valid_run_file_of_another_model_seed_run_index_or_trial_count_is_refused_and_redone() {
    let dir = scratch("foreign_runs");
    let exp = small_experiment(&dir, 2, 5);
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let reference = dir.join("reference.h5");
    std::fs::copy(out.join("summary.h5"), &reference).unwrap();
    let victim = out.join(VICTIM);

    // The control: the planned seed, run index and trials give a file merge accepts as is.
    let same = foreign_run(&dir, &out, "same", &["--seed", SEED, "--run-index", RUN_INDEX, "--trials", TRIALS]);
    std::fs::copy(&same, &victim).unwrap();
    run_ok(&["merge", s(&out)]);
    assert_same_summary(&out.join("summary.h5"), &reference);

    let cases: [(&str, Vec<&str>, String); 5] = [
        (
            "model",
            vec!["--seed", SEED, "--run-index", RUN_INDEX, "--trials", TRIALS, "--set", "learning.eta=0.07"],
            "its model differs from the plan's".into(),
        ),
        (
            "seed",
            vec!["--seed", "8", "--run-index", RUN_INDEX, "--trials", TRIALS],
            "seed 8 / run index 1, the plan has 7 / 1".into(),
        ),
        (
            "run_index",
            vec!["--seed", SEED, "--run-index", "0", "--trials", TRIALS],
            "seed 7 / run index 0, the plan has 7 / 1".into(),
        ),
        (
            "fewer_trials",
            vec!["--seed", SEED, "--run-index", RUN_INDEX, "--trials", "4"],
            "4 trials, the plan has 5".into(),
        ),
        (
            "more_trials",
            vec!["--seed", SEED, "--run-index", RUN_INDEX, "--trials", "6"],
            "6 trials, the plan has 5".into(),
        ),
    ];
    // Every case is tried and the failures reported together (each names the check missing).
    let summary = out.join("summary.h5");
    let same_summary = || spikenav::experiment::compare::compare_files(&summary, &reference).unwrap().is_empty();
    let mut failures = Vec::new();
    for (name, args, expected) in cases {
        let foreign = foreign_run(&dir, &out, name, &args);
        std::fs::copy(&foreign, &victim).unwrap();
        let o = spikenav().args(["merge", s(&out)]).output().unwrap();
        let e = stderr(&o);
        if o.status.code() != Some(2) {
            failures.push(format!("{name}: merge accepted a run file of another {name} (exit {:?})", o.status.code()));
        } else if !(e.contains("1 of 8 runs are missing or unreadable")
            && e.contains(s(&victim))
            && e.contains(&expected))
        {
            failures.push(format!("{name}: the error does not name the file and `{expected}`:\n{e}"));
        }
        if !same_summary() {
            failures.push(format!("{name}: merge replaced the summary with one built from the foreign file"));
        }
        let o = spikenav().args(["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]).output().unwrap();
        if !o.status.success() || !stdout(&o).contains("7 already finished, 1 run") || !same_summary() {
            failures.push(format!("{name}: --resume kept the foreign file: {}{}", stdout(&o), stderr(&o)));
            std::fs::copy(&same, &victim).unwrap();
            std::fs::copy(&reference, &summary).unwrap();
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A string dataset carries a content hash instead of fletcher32 (HDF5 cannot filter
/// variable-length data): one byte of one string changed in a summary is named by every
/// reader (`compare-summaries`, the checked open), as a flipped number byte is.
#[test]
fn a_string_dataset_with_one_byte_changed_is_named_as_damaged() {
    let dir = scratch("string_damage");
    let exp = small_experiment(&dir, 1, 2);
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let summary = out.join("summary.h5");
    let damaged = dir.join("damaged.h5");
    std::fs::copy(&summary, &damaged).unwrap();
    {
        use hdf5::types::VarLenUnicode;
        let f = hdf5::File::open_rw(&damaged).unwrap();
        let d = f.dataset("groups/model").unwrap();
        let mut v: Vec<VarLenUnicode> = d.read_raw().unwrap();
        let i = v.iter().position(|x| x.as_str() == "rate_fast").expect("the second model's name");
        v[i] = "rate_fasT".parse().unwrap();
        d.write_raw(&v).unwrap();
    }
    let e = spikenav::record::reader::open_checked(&damaged).expect_err("the damage is seen");
    let e = format!("{e:#}");
    assert!(e.contains("dataset /groups/model is damaged") && e.contains("content_hash"), "{e}");
    let o = spikenav().args(["compare-summaries", s(&summary), s(&damaged)]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("/groups/model"), "{}", stderr(&o));
    spikenav::record::reader::open_checked(&summary).expect("the undamaged summary reads");
}

/// Each run file of a folder stores the digest of the folder's `experiment.toml`
/// (`/@experiment_digest`): once that file is edited (here its report's criterion window, which
/// changes no run but would change the summary), `merge` and `--resume` refuse, naming a run
/// file, instead of summarising runs of one experiment under another.
#[test]
fn runs_of_an_experiment_toml_since_edited_are_refused_by_merge_and_resume() {
    let dir = scratch("foreign_digest");
    let exp = small_experiment(&dir, 2, 3);
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let stored = out.join("experiment.toml");
    let text = std::fs::read_to_string(&stored).unwrap();
    assert!(text.contains("criterion_window = 2"), "{text}");
    let edited = text.replace("criterion_window = 2", "criterion_window = 1");
    std::fs::write(&stored, &edited).unwrap();
    let summary = std::fs::read(out.join("summary.h5")).unwrap();

    let o = spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = stderr(&o);
    assert!(!o.status.success(), "merge accepted runs of another experiment.toml: {}", stdout(&o));
    assert!(e.contains("written for another experiment") && e.contains("runs/rate_p000_s000.h5"), "{e}");
    assert_eq!(std::fs::read(out.join("summary.h5")).unwrap(), summary, "the summary was replaced");

    let again = dir.join("edited.toml");
    std::fs::write(&again, &edited).unwrap();
    let o = spikenav().args(["experiment", s(&again), "--out", s(&out), "--resume", "--jobs", "1"]).output().unwrap();
    let e = stderr(&o);
    assert!(!o.status.success(), "--resume accepted runs of another experiment.toml: {}", stdout(&o));
    assert!(e.contains("written for another experiment") && e.contains("experiment.toml"), "{e}");

    // Growing the folder by seeds keeps its runs (the digest leaves `seeds` out).
    std::fs::write(&stored, &text).unwrap();
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--resume", "--seeds", "3", "--jobs", "1"]);
}
