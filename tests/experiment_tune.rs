//! `[tune]` (src/experiment/tune.rs): the learning rate chosen per cell on selection seeds and
//! reported on other seeds, with the chosen value in every report run, the whole selection
//! table in the summary, and the same summary whether the stages ran at once, in shards or
//! resumed.

mod common;

use common::{assert_same_summary, rate_model, run_ok, s, scratch};
use spikenav::experiment::folder::{load_plan, run_path};
use spikenav::experiment::summary::{read_run, HeldBack, Summary, TuneTable};
use std::path::{Path, PathBuf};

/// The summary of a finished stage folder, read from its run files in this process without
/// writing anything: a file this process writes can be inherited, with its HDF5 file lock, by a
/// `spikenav` child another test spawns at that moment, and then not reopen ("unable to lock
/// file"); the summaries on disk are the command's.
fn summary_of<'a>(plan: &'a spikenav::experiment::Plan, dir: &Path) -> Summary<'a> {
    let (runs, missing) = spikenav::experiment::merge::collect(plan, dir);
    assert!(missing.is_empty(), "{}: {missing:?}", dir.display());
    Summary::new(plan, runs.into_iter().map(Option::unwrap).collect())
}

fn tuned_experiment(dir: &Path) -> PathBuf {
    tuned_experiment_with(dir, "")
}

/// The tuned experiment with `extra` lines appended to its `[tune]` section.
fn tuned_experiment_with(dir: &Path, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "tuned"
models = ["{}"]
seed = 7
seeds = 3
trials = 8

[set]
task.max_steps = 300

[[axis]]
key = "learning.tau_c_ms"
values = [0.0, 448.142]

[tune]
key = "learning.eta"
factors = [0.25, 1.0, 4.0]
selection_seeds = 2
selection_first_run_index = 500
{extra}"#,
        rate_model()
    );
    let path = dir.join("tuned.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn each_cell_reports_the_eta_its_selection_seeds_chose_on_other_seeds() {
    let dir = scratch("tune_once");
    let exp = tuned_experiment(&dir);
    let out = dir.join("out");
    let printed = common::stdout(&run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "2"]));
    assert!(printed.contains("selection of learning.eta") && printed.contains("tuned per cell"), "{printed}");

    let sel = load_plan(&out.join("selection")).unwrap();
    let rep = load_plan(&out.join("report")).unwrap();
    // Selection: 2 points × 3 candidates × 2 seeds on run indices 500, 501; report on 0..3.
    assert_eq!(sel.runs.len(), 12);
    assert!(sel.runs.iter().all(|r| r.run_id.run_index >= 500));
    assert!(rep.runs.iter().all(|r| r.run_id.run_index < 3));

    let summary = summary_of(&sel, &out.join("selection"));
    let table = TuneTable::from_selection(&summary);
    // The rule, recomputed from the selection's runs: the fewest mean trials to criterion,
    // replacing ×1 only if it beats ×1 by more than one paired standard error.
    let base = table.factors.iter().position(|&f| f == 1.0).unwrap();
    let k = table.factors.len();
    for (cell, means) in table.mean.iter().enumerate() {
        let trials = |cand: usize| -> Vec<f64> {
            let g = &summary.groups[cell * k + cand];
            g.runs.iter().map(|&i| summary.criterion[i].map_or(9.0, |t| t as f64)).collect()
        };
        let best = (0..k).min_by(|&a, &b| means[a].partial_cmp(&means[b]).unwrap()).unwrap();
        let d: Vec<f64> = trials(best).iter().zip(trials(base)).map(|(x, y)| x - y).collect();
        let m = d.iter().sum::<f64>() / 2.0;
        let se = (((d[0] - m).powi(2) + (d[1] - m).powi(2)) / 2.0).sqrt();
        let want = if best != base && m < -se { best } else { base };
        assert_eq!(table.chosen[cell], want, "cell {cell}: means {means:?}, d {d:?}");
    }
    // Every report run ran with its cell's chosen η (read back from its run file's model).
    let base = common::rate_model_config(&[]).learning.eta;
    for r in &rep.runs {
        let cfg = rep.config(r).unwrap();
        let want = base * table.chosen_factors()[r.point];
        assert!((cfg.learning.eta - want).abs() < 1e-15, "{}: η {} vs chosen {want}", r.name, cfg.learning.eta);
        read_run(&run_path(r, &out.join("report")), &cfg, r, 8, &rep.experiment.digest()).unwrap();
    }
    let f = hdf5::File::open(out.join("report/summary.h5")).unwrap();
    let chosen: Vec<f64> = f.dataset("tune/chosen_value").unwrap().read_raw().unwrap();
    let tuned: Vec<f64> = f.dataset("groups/tuned_value").unwrap().read_raw().unwrap();
    assert_eq!(chosen, tuned);
    let mean: Vec<f64> = f.dataset("tune/selection_criterion_mean").unwrap().read_raw().unwrap();
    assert_eq!(mean, table.mean.concat(), "the whole selection table is stored");
}

#[test]
fn the_held_back_check_reruns_every_candidate_on_seeds_neither_stage_used() {
    let dir = scratch("tune_holdout");
    let exp = tuned_experiment_with(&dir, "holdout_seeds = 3\nholdout_first_run_index = 700\n");
    let out = dir.join("out");
    let printed = common::stdout(&run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "2"]));
    assert!(printed.contains("held-back check (3 seeds per candidate, run indices from 700"), "{printed}");

    let (sel, rep, held) = (
        load_plan(&out.join("selection")).unwrap(),
        load_plan(&out.join("report")).unwrap(),
        load_plan(&out.join("holdout")).unwrap(),
    );
    // 2 points × 3 candidates × 3 held-back seeds, on run indices no other stage used.
    assert_eq!(held.runs.len(), 18);
    let indices = |p: &spikenav::experiment::Plan| -> std::collections::BTreeSet<u64> {
        p.runs.iter().map(|r| r.run_id.run_index).collect()
    };
    assert_eq!(indices(&held), [700, 701, 702].into());
    assert!(indices(&held).is_disjoint(&indices(&sel)) && indices(&held).is_disjoint(&indices(&rep)));
    // Every candidate, with its own η, as in the selection.
    let base = common::rate_model_config(&[]).learning.eta;
    for r in &held.runs {
        let want = base * held.factor(r).unwrap();
        assert!((held.config(r).unwrap().learning.eta - want).abs() < 1e-15, "{}", r.name);
    }
    // The stages before it store the text they had before the check existed.
    for stage in ["selection", "report"] {
        let text = std::fs::read_to_string(out.join(stage).join("experiment.toml")).unwrap();
        assert!(!text.contains("holdout"), "{stage}: {text}");
    }

    // The check, recomputed: the chosen candidate is the selection's; the best is the fewest
    // mean on the held-back seeds; chosen − best is their paired difference.
    // Read, not merged again: the summaries are the command's (no second writer in the test).
    let table = TuneTable::from_selection(&summary_of(&sel, &out.join("selection")));
    let hs = summary_of(&held, &out.join("holdout"));
    let check = HeldBack::new(&table, &hs).unwrap();
    assert_eq!(check.chosen, table.chosen);
    for (c, means) in check.mean.iter().enumerate() {
        assert!(means.iter().all(|&m| means[check.best[c]] <= m), "cell {c}: best {} of {means:?}", check.best[c]);
        let (d, _) = check.chosen_minus_best[c];
        assert!((d - (means[check.chosen[c]] - means[check.best[c]])).abs() < 1e-9, "cell {c}");
        // The held-back means are those of the held-back runs, not of the selection's.
        let k = check.factors.len();
        assert_eq!(hs.groups[c * k].criterion_mean, means[0]);
    }
    // scripts/tables.py's holdout kind (the docs' tables) reads the same numbers from the two
    // summaries as the check the command printed: chosen and best, cell by cell.
    let py = std::process::Command::new(common::venv_python())
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/tables.py"))
        .args(["holdout", s(&out.join("report/summary.h5")), s(&out.join("holdout/summary.h5"))])
        .output()
        .unwrap();
    assert!(py.status.success(), "{}", common::describe("tables.py holdout", &py));
    let table = common::stdout(&py);
    let printed_cells: Vec<Vec<String>> = printed
        .lines()
        .skip_while(|l| !l.starts_with("held-back check"))
        .skip(2)
        .take(2)
        .map(|l| l.split('×').skip(1).map(|c| c.split_once(' ').unwrap().1.trim().to_string()).collect())
        .collect();
    assert_eq!(printed_cells.len(), 2, "{printed}");
    for (cell, line) in printed_cells.iter().zip(table.lines().skip(2)) {
        let cols: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let best = cols[4].split_once(": ").unwrap().1;
        assert_eq!(
            (cell[0].as_str(), cell[1].split("  ").next().unwrap().trim()),
            (cols[3], best),
            "{line}\n{printed}"
        );
    }
    // `merge` given the tuned folder itself names its stages and the summary.
    let o = common::spikenav().args(["merge", s(&out)]).output().unwrap();
    let e = common::stderr(&o);
    assert!(!o.status.success() && e.contains("tuned experiment's folder") && e.contains("report/summary.h5"), "{e}");
    // Overlapping run indices are refused before anything runs, naming the field.
    let bad = tuned_experiment_with(&dir, "holdout_seeds = 3\nholdout_first_run_index = 501\n");
    let o = common::spikenav().args(["experiment", s(&bad), "--out", s(&dir.join("bad"))]).output().unwrap();
    let e = common::stderr(&o);
    assert!(!o.status.success() && e.contains("tune.holdout_first_run_index") && !dir.join("bad").exists(), "{e}");
}

#[test]
fn shards_and_resume_give_the_same_summaries() {
    let dir = scratch("tune_shards");
    let exp = tuned_experiment(&dir);
    let (once, sharded) = (dir.join("once"), dir.join("sharded"));
    run_ok(&["experiment", s(&exp), "--out", s(&once), "--jobs", "1"]);
    // First pass: each shard runs its slice of the selection; the second its slice of the report.
    for resume in [false, true] {
        for i in ["0/2", "1/2"] {
            let mut args = vec!["experiment", s(&exp), "--out", s(&sharded), "--jobs", "1", "--shard", i];
            if resume {
                args.push("--resume");
            }
            run_ok(&args);
        }
    }
    run_ok(&["merge", s(&sharded.join("report"))]);
    assert_same_summary(&once.join("selection/summary.h5"), &sharded.join("selection/summary.h5"));
    assert_same_summary(&once.join("report/summary.h5"), &sharded.join("report/summary.h5"));
    // An experiment without [tune] stays one fixed-η stage and says so.
    let out = common::stdout(&run_ok(&[
        "experiment",
        s(&common::small_experiment(&dir, 1, 2)),
        "--out",
        s(&dir.join("plain")),
    ]));
    assert!(out.contains("fixed in every cell"), "{out}");
    // --fixed-eta drops [tune]: one stage at the model's η, no selection.
    let fixed = dir.join("fixed");
    let out = common::stdout(&run_ok(&["experiment", s(&exp), "--out", s(&fixed), "--fixed-eta"]));
    assert!(out.contains("fixed in every cell") && !fixed.join("selection").exists(), "{out}");
    assert!(fixed.join("summary.h5").exists());
}

/// A tuned experiment of `trials` trials (with `extra` sections) whose second candidate,
/// η × 1e300, makes δ NaN within a few steps: it diverges on every selection seed.
fn diverging_experiment(dir: &Path, trials: usize, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "tuned_diverging"
models = ["{}"]
seed = 7
seeds = 2
trials = {trials}

[set]
task.max_steps = 300

{extra}
[tune]
key = "learning.eta"
factors = [1.0, 1e300]
selection_seeds = 2
"#,
        rate_model()
    );
    let exp = dir.join("diverging.toml");
    std::fs::write(&exp, text).unwrap();
    exp
}

#[test]
fn a_diverging_candidate_counts_as_not_reached_instead_of_stopping_the_experiment() {
    let dir = scratch("tune_diverge");
    let exp = diverging_experiment(&dir, 4, "");
    let out = dir.join("out");
    let printed = common::stdout(&run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]));
    assert!(printed.contains("(0/2 2d)") && printed.contains("(2 in all)"), "{printed}");
    let runs: Vec<String> = std::fs::read_dir(out.join("selection/runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for r in ["rate_p000_t1_s000", "rate_p000_t1_s001"] {
        assert!(runs.contains(&format!("{r}.diverged.toml")), "{r}: {runs:?}");
        assert!(!runs.contains(&format!("{r}.h5")), "{r}: a diverged run has no finished run file");
    }
    let f = hdf5::File::open(out.join("report/summary.h5")).unwrap();
    let diverged: Vec<u32> = f.dataset("tune/selection_diverged").unwrap().read_raw().unwrap();
    assert_eq!(diverged, vec![0, 2]);
    let reached: Vec<u32> = f.dataset("tune/selection_reached").unwrap().read_raw().unwrap();
    assert_eq!(reached[1], 0, "a diverged run never reaches the criterion");
    let chosen: Vec<f64> = f.dataset("tune/chosen_factor").unwrap().read_raw().unwrap();
    assert_eq!(chosen, vec![1.0]);
    let sel = hdf5::File::open(out.join("selection/summary.h5")).unwrap();
    let div_trial: Vec<u32> = sel.dataset("runs/diverged_in_trial").unwrap().read_raw().unwrap();
    assert_eq!(&div_trial[..2], &[0, 0]);
    assert!(div_trial[2..].iter().all(|&k| k == 1), "{div_trial:?}");
    // --resume takes the markers for finished runs: nothing is redone, the summaries are the same.
    let kept = dir.join("selection_before.h5");
    std::fs::copy(out.join("selection/summary.h5"), &kept).unwrap();
    let printed = common::stdout(&run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1", "--resume"]));
    assert!(printed.contains("4 runs in the slice, 4 already finished, 0 run"), "{printed}");
    assert_same_summary(&kept, &out.join("selection/summary.h5"));
}

/// A diverged run's trials from the one it diverged in on count as failures (latency
/// `task.max_steps`, censored) and the run as not reached — in a setup where the filler
/// matters: 6 trials and a 2-trial criterion window, so trials filled as one-step successes
/// would reach the criterion, lower the candidate's mean latency and its censored fraction.
#[test]
fn a_diverged_runs_remaining_trials_count_as_failures_not_as_successes() {
    let dir = scratch("tune_diverge_filler");
    let exp = diverging_experiment(&dir, 6, "[report]\nblocks = [[1, 6]]\ncriterion_window = 2\n");
    let out = dir.join("out");
    run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "1"]);
    let sel = hdf5::File::open(out.join("selection/summary.h5")).unwrap();
    let div_trial: Vec<u32> = sel.dataset("runs/diverged_in_trial").unwrap().read_raw().unwrap();
    assert_eq!(div_trial, [0, 0, 1, 1], "the 1e300 candidate diverges in trial 1 on both seeds");
    let latency = sel.dataset("runs/latency").unwrap().read_2d::<u32>().unwrap();
    let censored = sel.dataset("runs/censored").unwrap().read_2d::<bool>().unwrap();
    for r in 2..4 {
        assert!(
            latency.row(r).iter().all(|&l| l == 300) && censored.row(r).iter().all(|&c| c),
            "diverged run {r}: every trial from the divergence on is a failure (latency 300, censored), got \
             latency {:?}, censored {:?}",
            latency.row(r),
            censored.row(r)
        );
    }
    let mean = sel.dataset("groups/mean_latency").unwrap().read_2d::<f64>().unwrap();
    let cens: Vec<f64> = sel.dataset("groups/censored_fraction").unwrap().read_raw().unwrap();
    let reached: Vec<u32> = sel.dataset("groups/criterion_reached").unwrap().read_raw().unwrap();
    assert_eq!((mean[[1, 0]], cens[1], reached[1]), (300.0, 1.0, 0), "the diverged candidate's group");
    let crit: Vec<f64> = sel.dataset("runs/trials_to_criterion").unwrap().read_raw().unwrap();
    assert!(crit[2..].iter().all(|c| c.is_nan()), "a diverged run never reaches the criterion: {crit:?}");
}

/// Copy the folder `from` to `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// The bytes of every file of `dir/runs`.
fn run_files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn a_finished_selection_is_read_again_with_another_margin_without_running_it_again() {
    let dir = scratch("tune_margin");
    let exp = tuned_experiment_with(&dir, "holdout_seeds = 2\nholdout_first_run_index = 700\n");
    let first = dir.join("first");
    run_ok(&["experiment", s(&exp), "--out", s(&first), "--jobs", "2"]);
    // The same experiment with the plain fewest-mean rule, on the finished selection and
    // held-back stages (the report is the rule's and runs anew).
    let dir0 = dir.join("margin0");
    std::fs::create_dir_all(&dir0).unwrap();
    let exp0 =
        tuned_experiment_with(&dir0, "holdout_seeds = 2\nholdout_first_run_index = 700\nswitch_margin_se = 0.0\n");
    let again = dir.join("again");
    for stage in ["selection", "holdout"] {
        copy_dir(&first.join(stage), &again.join(stage));
    }
    let before: Vec<_> = ["selection", "holdout"].iter().flat_map(|st| run_files(&again.join(st))).collect();

    // Without --resume the folder is refused, as for any non-empty folder; with --resume and
    // another change besides the margin it is another experiment.
    let o = common::spikenav().args(["experiment", s(&exp0), "--out", s(&again)]).output().unwrap();
    assert!(!o.status.success() && common::stderr(&o).contains("--resume"), "{}", common::stderr(&o));
    let o = common::spikenav()
        .args(["experiment", s(&exp0), "--out", s(&again), "--resume", "--trials", "9"])
        .output()
        .unwrap();
    assert!(!o.status.success() && common::stderr(&o).contains("different experiment"), "{}", common::stderr(&o));

    let printed = common::stdout(&run_ok(&["experiment", s(&exp0), "--out", s(&again), "--resume", "--jobs", "2"]));
    assert!(printed.contains("12 runs in the slice, 12 already finished, 0 run"), "{printed}");
    let after: Vec<_> = ["selection", "holdout"].iter().flat_map(|st| run_files(&again.join(st))).collect();
    assert_eq!(before, after, "the selection's and the held-back runs are kept byte for byte");
    let sel = load_plan(&again.join("selection")).unwrap();
    assert_eq!(sel.experiment.file.tune.as_ref().unwrap().switch_margin_se, 0.0, "the stored rule is the new one");
    // The choice is the fewest mean (ties: nearest 1, then smaller), and the report ran with it.
    let table = TuneTable::from_selection(&summary_of(&sel, &again.join("selection")));
    let factors = &table.factors;
    for (cell, means) in table.mean.iter().enumerate() {
        let key = |k: usize| (means[k], factors[k].ln().abs(), factors[k]);
        let best = (0..factors.len()).min_by(|&a, &b| key(a).partial_cmp(&key(b)).unwrap()).unwrap();
        assert_eq!(table.chosen[cell], best, "cell {cell}: means {means:?}");
    }
    let rep = load_plan(&again.join("report")).unwrap();
    assert_eq!(rep.experiment.file.tune.as_ref().unwrap().chosen_factors, table.chosen_factors());
    assert!(again.join("report/summary.h5").exists() && again.join("holdout/summary.h5").exists());
}
