//! Invalid experiment files are refused with errors that name the field; the shipped
//! experiment files parse and cover what docs/model.md §5 asks for.

mod common;
use common::*;
use spikenav::experiment::config::CliOverrides;
use spikenav::experiment::{Experiment, Plan};
use std::path::Path;

fn load_err(dir: &Path, text: &str) -> String {
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    match Experiment::load(&path, &CliOverrides::default()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn invalid_experiments_name_the_field() {
    let dir = scratch("errors");
    let m = rate_model();
    let base = format!("models = [\"{m}\"]\nseed = 1\nseeds = 2\ntrials = 3\n");
    let cases: Vec<(String, &[&str])> = vec![
        (format!("{base}seedz = 3\n"), &["seedz"]),
        (base.replace("seeds = 2", "seeds = 0"), &["seeds", "0", "≥ 1"]),
        (base.replace("trials = 3", "trials = 0"), &["trials"]),
        (format!("{base}[[axis]]\nkey = \"learning.tau_cc_ms\"\nvalues = [1.0]\n"), &["learning.tau_cc_ms"]),
        (format!("{base}[[axis]]\nkey = \"learning.gamma\"\nvalues = [1.5]\n"), &["learning.gamma", "1.5", "[0, 1)"]),
        (format!("{base}[[axis]]\nkey = \"learning.eta\"\nvalues = []\n"), &["learning.eta", "non-empty"]),
        (format!("{base}[[axis]]\nkey = \"learning.eta\"\nvalues = [0.1]\nfrom = 0.1\n"), &["learning.eta", "either"]),
        (format!("{base}[[axis]]\nkey = \"learning.eta\"\nfrom = 0.1\nto = 1\nsteps = 1\n"), &["steps", "≥ 2"]),
        (format!("{base}[[axis]]\nkey = \"learning.eta\"\nvalues = [0.1]\nvalue = 2\n"), &["value"]),
        (format!("{base}[set]\nlearning.etaa = 0.1\n"), &["learning.etaa"]),
        (format!("{base}[recording]\nmap_trial = [1]\n"), &["map_trial"]),
        (format!("{base}[report]\nblocks = [[3, 1]]\n"), &["report.blocks", "[3, 1]"]),
        (format!("{base}[report]\ncriterion_factor = -1.0\n"), &["report.criterion_factor"]),
        (base.replace(&format!("[\"{m}\"]"), "[\"models/nonexistent.toml\"]"), &["models[0]", "nonexistent"]),
        (base.replace(&format!("[\"{m}\"]"), &format!("[\"{m}\", \"{m}\"]")), &["models[1].name", "rate"]),
        (base.replace(&format!("[\"{m}\"]"), &format!("[{{ path = \"{m}\", sett = {{}} }}]")), &["models[0]", "sett"]),
        (base.replace(&format!("[\"{m}\"]"), "[]"), &["models"]),
        (
            base.replace(&format!("[\"{m}\"]"), &format!("[{{ path = \"{m}\", shadow = true }}]")),
            &["models[0].shadow", "spiking models", "rate model"],
        ),
    ];
    for (text, needles) in &cases {
        let e = load_err(&dir, text);
        for n in *needles {
            assert!(e.contains(n), "error for\n{text}\nshould mention `{n}`: {e}");
        }
        assert!(e.contains("bad.toml"), "error should name the file: {e}");
    }
}

#[test]
fn cli_refuses_unknown_models_and_bad_shards() {
    let dir = scratch("cli_errors");
    let exp = small_experiment(&dir, 1, 1);
    let out =
        spikenav().args(["experiment", s(&exp), "--out", s(&dir.join("o")), "--model", "spiky"]).output().unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("spiky") && stderr(&out).contains("rate_fast"), "{}", stderr(&out));
    let out = spikenav().args(["experiment", s(&exp), "--out", s(&dir.join("o")), "--shard", "2/2"]).output().unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--shard"), "{}", stderr(&out));
}

fn shipped(name: &str, only: &[&str]) -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments").join(name);
    let cli = CliOverrides { models: only.iter().map(|s| s.to_string()).collect(), ..Default::default() };
    Plan::new(Experiment::load(&path, &cli).unwrap()).unwrap()
}

fn spiking_available() -> bool {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/spiking.toml").exists()
}

#[test]
fn shipped_experiments_cover_the_spec() {
    let fig2 = shipped("fig2.toml", &["rate"]);
    assert!(fig2.experiment.file.seeds >= 20 && fig2.experiment.file.trials >= 50);
    let cfg = fig2.config(&fig2.runs[0]).unwrap();
    assert!(cfg.recording.map_trials.contains(&10), "Fig. 2b: the map after trial 10");

    let tau = shipped("tau_sweep.toml", &["rate"]);
    let alphas: Vec<f64> = (0..tau.points.len())
        .map(|p| {
            let run = tau.runs.iter().find(|r| r.point == p).unwrap();
            let c = tau.config(run).unwrap();
            c.learning.alpha(c.theta.cycle_ms())
        })
        .collect();
    let gamma = tau.config(&tau.runs[0]).unwrap().learning.gamma;
    assert_eq!(alphas[0], 0.0, "τ_c = 0: no trace");
    assert!(alphas.iter().any(|a| (a - 0.8).abs() < 1e-6), "the default α = 0.8");
    assert!(alphas.iter().any(|&a| (a - 0.95).abs() < 1e-4), "α = 0.95 (model §3: fails)");
    assert!(alphas.iter().filter(|&&a| a > gamma).count() >= 2, "several points with α > γ");

    for (name, models) in [("fig2.toml", 2), ("tau_sweep.toml", 2), ("raster.toml", 1)] {
        let text =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments").join(name)).unwrap();
        assert!(text.contains("models/spiking.toml"), "{name} names the spiking model");
        if spiking_available() {
            let plan = shipped(name, &[]);
            assert_eq!(plan.experiment.models.len(), models);
        }
    }
    if spiking_available() {
        let raster = shipped("raster.toml", &[]);
        let cfg = raster.config(&raster.runs[0]).unwrap();
        assert!(!cfg.recording.spike_trials.is_empty(), "raster records chosen trials' spikes");
    }
}
