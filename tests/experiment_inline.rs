//! Sweeps from the command line: `--axis KEY=V1,V2` gives the summary of the same axis written
//! in the file, and a model file with `--axis` is a one-model sweep (resumable like any other).

mod common;
use common::*;

#[test]
fn an_inline_axis_equals_the_axis_in_the_file_and_a_model_file_sweeps() {
    let dir = scratch("experiment-inline");
    let exp = small_experiment(&dir, 2, 3);
    let text = std::fs::read_to_string(&exp).unwrap();
    let written = dir.join("written.toml");
    std::fs::write(&written, format!("{text}\n[[axis]]\nkey = \"learning.gamma\"\nvalues = [0.8, 0.9]\n")).unwrap();
    let (inline, file) = (dir.join("inline"), dir.join("file"));
    run_ok(&["experiment", s(&exp), "--axis", "learning.gamma=0.8,0.9", "--out", s(&inline), "--jobs", "1"]);
    run_ok(&["experiment", s(&written), "--out", s(&file), "--jobs", "1"]);
    // The names differ (file stems), so compare the tables below the first line.
    let table = |d: &std::path::Path| {
        stdout(&run_ok(&["merge", s(d)]))
            .lines()
            .skip(1)
            .filter(|l| !l.starts_with("wrote"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(table(&inline), table(&file));
    assert!(table(&inline).contains("learning.gamma=0.9"));

    let model = rate_model();
    let swept = dir.join("model-sweep");
    let args = ["experiment", &model, "--axis", "learning.gamma=0.8,0.9", "--seeds", "2", "--trials", "3"];
    let printed = stdout(&run_ok(&[&args[..], &["--out", s(&swept), "--jobs", "1"]].concat()));
    assert!(printed.contains("4 runs in the slice") && printed.contains("learning.gamma=0.8"), "{printed}");
    let again = stdout(&run_ok(&[&args[..], &["--out", s(&swept), "--jobs", "1", "--resume"]].concat()));
    assert!(again.contains("4 already finished, 0 run"), "{again}");
}
