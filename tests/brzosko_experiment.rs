//! An experiment of the Brzosko et al. 2017 kind reports the kind's own measures
//! (`experiment::summary::driven`): its summary's `/groups/{success_fraction,
//! discovered_fraction, time_to_goal_s, old_goal_fraction}` equal the measures recomputed here
//! from the run files' `/trials/time_to_goal_ms`, `old_goal_first_ms` and `goal_index`; the
//! 2003 model's criterion, which needs an optimal latency this task does not have, is NaN; the
//! printed table shows the measures and no criterion column.

mod common;
use common::*;

const TRIALS: usize = 22;
const BLOCKS: [[usize; 2]; 3] = [[1, 5], [6, 20], [21, 22]];

fn experiment(dir: &std::path::Path) -> std::path::PathBuf {
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/brzosko2017.toml");
    let m = model.display();
    let text = format!(
        r#"name = "brzosko-small"
models = [
  {{ name = "ach_on", path = "{m}", set = {{ "brzosko.plasticity.ach" = true, "brzosko.task.timeout_ms" = 2000, "brzosko.recording.position_every_ms" = 0 }} }},
  {{ name = "ach_off", path = "{m}", set = {{ "brzosko.plasticity.ach" = false, "brzosko.task.timeout_ms" = 2000, "brzosko.recording.position_every_ms" = 0 }} }},
]
seed = 11
seeds = 4
trials = {TRIALS}
[report]
blocks = [[1, 5], [6, 20], [21, 22]]
"#
    );
    let path = dir.join("brzosko-small.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn column(f: &hdf5::File, name: &str) -> Vec<f64> {
    f.dataset(name).unwrap().read_raw().unwrap()
}

/// Mean of each run's block mean over the non-NaN trials (runs without one left out).
fn block_measure(per_run: &[Vec<f64>], b: [usize; 2]) -> f64 {
    let means: Vec<f64> = per_run
        .iter()
        .filter_map(|x| {
            let v: Vec<f64> = x[b[0] - 1..b[1]].iter().copied().filter(|v| !v.is_nan()).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        })
        .collect();
    if means.is_empty() {
        f64::NAN
    } else {
        means.iter().sum::<f64>() / means.len() as f64
    }
}

#[test]
fn the_summary_has_the_kinds_own_measures_and_no_criterion() {
    let dir = scratch("brzosko-experiment");
    let out = dir.join("out");
    let printed = stdout(&run_ok(&["experiment", s(&experiment(&dir)), "--out", s(&out), "--jobs", "1"]));
    assert!(printed.contains("success_fraction") && printed.contains("old_goal_fraction"), "{printed}");
    assert!(!printed.contains("criterion"), "the 2003 model's criterion column in a Brzosko table:\n{printed}");

    let summary = hdf5::File::open(out.join("summary.h5")).unwrap();
    assert!(column(&summary, "runs/trials_to_criterion").iter().all(|x| x.is_nan()));
    assert!(column(&summary, "groups/criterion_mean").iter().all(|x| x.is_nan()));
    for (g, model) in ["ach_on", "ach_off"].iter().enumerate() {
        // The measures per trial, from each run file, written out independently of the summary.
        let (mut success, mut discovered, mut time_s, mut old) = (vec![], vec![], vec![], vec![]);
        for r in 0..4 {
            let f = hdf5::File::open(out.join(format!("runs/{model}_p000_s{r:03}.h5"))).unwrap();
            let t = column(&f, "trials/time_to_goal_ms");
            let o = column(&f, "trials/old_goal_first_ms");
            let goal = column(&f, "trials/goal_index");
            assert_eq!(goal[19..21], [0.0, 1.0], "the goal moves at trial 21");
            success.push(t.iter().map(|x| if x.is_nan() { 0.0 } else { 1.0 }).collect::<Vec<_>>());
            time_s.push(t.iter().map(|x| x / 1000.0).collect::<Vec<_>>());
            let mut d = Vec::new();
            for k in 0..TRIALS {
                let first = (0..=k).rev().take_while(|&j| goal[j] == goal[k]).last().unwrap();
                d.push(if t[first..=k].iter().any(|x| !x.is_nan()) { 1.0 } else { 0.0 });
            }
            discovered.push(d);
            old.push(
                (0..TRIALS)
                    .map(|k| {
                        if goal[k] == 0.0 {
                            f64::NAN
                        } else if o[k].is_nan() {
                            0.0
                        } else {
                            1.0
                        }
                    })
                    .collect::<Vec<_>>(),
            );
        }
        for (name, per_run) in [
            ("success_fraction", &success),
            ("discovered_fraction", &discovered),
            ("time_to_goal_s", &time_s),
            ("old_goal_fraction", &old),
        ] {
            let got = column(&summary, &format!("groups/{name}"));
            for (b, block) in BLOCKS.iter().enumerate() {
                let (want, have) = (block_measure(per_run, *block), got[g * BLOCKS.len() + b]);
                assert!(
                    (want.is_nan() && have.is_nan()) || (want - have).abs() < 1e-12,
                    "{model} {name} trials {}-{}: summary {have}, run files {want}",
                    block[0],
                    block[1]
                );
            }
        }
    }
}
