//! `experiment --resume --seeds N` grows a sweep: the runs already in the folder are kept
//! byte for byte, only the new replicates run, and the summary equals that of the larger
//! sweep run at once. Any other change to the experiment is still refused.

mod common;
use common::*;

#[test]
fn resume_with_more_seeds_keeps_the_old_runs_and_covers_all_in_the_summary() {
    let dir = scratch("experiment-grow");
    let exp = small_experiment(&dir, 2, 3);
    let (grown, whole) = (dir.join("grown"), dir.join("whole"));
    run_ok(&["experiment", s(&exp), "--out", s(&grown), "--jobs", "1"]);
    let old: Vec<(std::path::PathBuf, Vec<u8>)> = std::fs::read_dir(grown.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    assert_eq!(old.len(), 8, "2 models × 2 points × 2 seeds");

    // Another change (trials) with --resume is still a different experiment.
    let o = spikenav().args(["experiment", s(&exp), "--out", s(&grown), "--resume", "--trials", "4"]).output().unwrap();
    assert!(!o.status.success() && stderr(&o).contains("different experiment"), "{}", stderr(&o));

    let printed =
        stdout(&run_ok(&["experiment", s(&exp), "--out", s(&grown), "--resume", "--seeds", "3", "--jobs", "1"]));
    assert!(printed.contains("12 runs in the slice, 8 already finished, 4 run"), "{printed}");
    for (p, bytes) in &old {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{} was rewritten", p.display());
    }
    run_ok(&["experiment", s(&exp), "--out", s(&whole), "--seeds", "3", "--jobs", "1"]);
    assert_same_summary(&grown.join("summary.h5"), &whole.join("summary.h5"));
}
