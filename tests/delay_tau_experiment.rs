//! The `delay_tau` experiment (docs/model.md §9): the shipped file plans D × τ_c × both models with
//! paired seeds, and `analysis/delay_tau.py` draws its figure and tables from a real (reduced)
//! summary written by `spikenav experiment`.

mod common;

use common::{run_ok, s, scratch, venv_python};
use spikenav::config::spiking::TagKernelKind;
use spikenav::experiment::config::CliOverrides;
use spikenav::experiment::{Experiment, Plan};
use std::path::Path;
use std::process::Command;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_delay_tau_covers_the_issue_grid_with_paired_seeds() {
    let exp = Experiment::load(&repo().join("experiments/delay_tau.toml"), &CliOverrides::default()).unwrap();
    let plan = Plan::new(exp).unwrap();
    let f = &plan.experiment.file;
    assert!(f.seeds >= 20 && f.trials >= 30, "≥ 20 paired seeds × 30 trials");
    let names: Vec<&str> = plan.experiment.models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["rate", "spiking"]);
    let mut grid = Vec::new();
    for p in 0..plan.points.len() {
        let run = plan.runs.iter().find(|r| r.point == p).unwrap();
        let c = plan.config(run).unwrap();
        grid.push((c.learning.dopamine_delay_ms, c.learning.tau_c_ms));
    }
    let ds = [0.0, 100.0, 300.0, 1000.0, 2000.0, 3000.0];
    let taus = [100.0, 200.0, 448.142, 949.122, 1949.6, 3000.0, 5000.0];
    let want: Vec<(f64, f64)> = ds.iter().flat_map(|&d| taus.iter().map(move |&t| (d, t))).collect();
    assert_eq!(grid, want);
    assert_eq!(plan.runs.len(), 2 * ds.len() * taus.len() * f.seeds);
    // Paired: replicate r has the same run id at every point and in both models.
    for r in &plan.runs {
        assert_eq!(r.run_id.run_index, r.replicate as u64);
        assert_eq!(r.run_id.seed, f.seed);
    }
}

#[test]
fn shipped_delay_tau_rise_decay_pairs_with_delay_tau_on_valid_kernels() {
    let load = |f: &str| Plan::new(Experiment::load(&repo().join(f), &CliOverrides::default()).unwrap()).unwrap();
    let (rd, base) = (load("experiments/delay_tau_rise_decay.toml"), load("experiments/delay_tau.toml"));
    let (f, g) = (&rd.experiment.file, &base.experiment.file);
    assert!(f.seeds >= 20 && f.trials == g.trials && f.seed == g.seed, "paired with delay_tau");
    let mut taus = Vec::new();
    for p in 0..rd.points.len() {
        let run = rd.runs.iter().find(|r| r.point == p).unwrap();
        let c = rd.config(run).unwrap();
        let s = c.spiking.as_ref().expect("a spiking model");
        assert_eq!(s.tag_kernel, TagKernelKind::RiseDecay);
        assert!(s.tau_rise_ms < c.learning.tau_c_ms, "τ_rise {} ≥ τ_c {}", s.tau_rise_ms, c.learning.tau_c_ms);
        taus.push(c.learning.tau_c_ms);
    }
    assert!(taus.contains(&448.142) && taus.contains(&5000.0));
}

#[test]
fn delay_tau_py_draws_the_figure_from_a_reduced_sweep() {
    let dir = scratch("delay_tau_py");
    let (rate, spiking) = (common::rate_model(), repo().join("models/spiking.toml").display().to_string());
    // A reduced sweep (3 seeds × 4 trials, D ∈ {0, 250} ms) of `models` over `taus`, run into
    // DIR/out_NAME; its summary.
    let sweep = |name: &str, models: String, taus: &str| {
        let exp = dir.join(format!("{name}.toml"));
        let text = format!(
            "name = \"{name}\"\nmodels = [{models}]\nseed = 2003\nseeds = 3\ntrials = 4\n[set]\n\
             task.max_steps = 150\n[[axis]]\nkey = \"learning.dopamine_delay_ms\"\nvalues = [0.0, 250.0]\n\
             [[axis]]\nkey = \"learning.tau_c_ms\"\nvalues = [{taus}]\n"
        );
        std::fs::write(&exp, text).unwrap();
        let out = dir.join(format!("out_{name}"));
        run_ok(&["experiment", s(&exp), "--out", s(&out), "--jobs", "2"]);
        out
    };
    let out = sweep(
        "delay_tau_small",
        format!(r#"{{ name = "rate", path = "{rate}" }}, {{ name = "spiking", path = "{spiking}" }}"#),
        "200.0, 948.0",
    );
    // A second summary (another model, its own τ_c axis), read together with the first.
    let rd = r#"set = { "spiking.tag_kernel" = "rise_decay", "spiking.tau_rise_ms" = 150.0 }"#;
    let out_rd =
        sweep("delay_tau_rd_small", format!(r#"{{ name = "spiking_rd", path = "{spiking}", {rd} }}"#), "948.0");
    let py = venv_python();
    let png = dir.join("delay_tau.png");
    let o = Command::new(py)
        .arg(repo().join("analysis/delay_tau.py"))
        .arg(out.join("summary.h5"))
        .arg(out_rd.join("summary.h5"))
        .args(["-o", s(&png), "--table", "--boot", "200"])
        .env("MPLBACKEND", "Agg")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}\n{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000, "{} bytes", bytes.len());
    for want in [
        "### rate: trials to criterion",
        "### spiking: trials to criterion",
        "### spiking_rd: trials to criterion",
        "best τ_c per D",
        "| 250 |",
    ] {
        assert!(text.contains(want), "no {want:?} in\n{text}");
    }
    // A summary without the D axis is refused with the missing name.
    let bad = Command::new(py)
        .arg(repo().join("analysis/delay_tau.py"))
        .arg(out.join("runs/rate_p000_s000.h5"))
        .args(["-o", s(&dir.join("x.png"))])
        .output()
        .unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("/runs"));
    // The same summary twice: one model from two files is refused, naming it.
    let twice = Command::new(py)
        .arg(repo().join("analysis/delay_tau.py"))
        .args([out.join("summary.h5"), out.join("summary.h5")])
        .args(["-o", s(&dir.join("y.png"))])
        .output()
        .unwrap();
    assert!(!twice.status.success() && String::from_utf8_lossy(&twice.stderr).contains("'rate'"));
}
