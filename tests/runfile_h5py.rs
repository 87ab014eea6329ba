//! The run file as other tools see it: the `spikenav` binary writes a run file, and
//! `analysis/check_runfile.py` reads it back with h5py and checks every name, shape and dtype of
//! the run-file contract (docs/model.md §6, `src/record/runfile.rs`), including the SONATA spike layout;
//! `analysis/fig2.py` must draw a figure from it.
//!
//! Needs Python 3 with `venv` and the packages of `analysis/requirements.txt`, which
//! `scripts/ensure-venv.sh` installs into `.venv` on first use (once; later runs reuse it).
//! Add a model by calling [`check_with_h5py`] on its run file.

mod common;
use common::{describe, venv_python};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch folder for one test, removed by [`Scratch`]'s drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("spikenav-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("creating scratch folder");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run `spikenav run MODEL --trials N --out OUT [extra…]` and return OUT.
pub fn spikenav_run(model: &str, trials: usize, seed: u64, out: &Path, extra: &[&str]) -> PathBuf {
    let o = Command::new(env!("CARGO_BIN_EXE_spikenav"))
        .arg("run")
        .arg(repo().join(model))
        .args(["--trials", &trials.to_string(), "--seed", &seed.to_string()])
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("running spikenav");
    assert!(o.status.success(), "{}", describe(&format!("spikenav run {model}"), &o));
    assert!(out.exists(), "spikenav run {model} wrote no {}", out.display());
    out.to_path_buf()
}

/// Check a run file against the run-file contract with h5py (`analysis/check_runfile.py`).
pub fn check_with_h5py(path: &Path) {
    let o = Command::new(venv_python())
        .arg(repo().join("analysis/check_runfile.py"))
        .arg(path)
        .output()
        .expect("running analysis/check_runfile.py");
    assert!(o.status.success(), "{}", describe(&format!("check_runfile.py {}", path.display()), &o));
}

/// Run an analysis script with the venv python and assert it wrote a PNG at `png`.
pub fn assert_draws_png(script: &str, args: &[&Path], extra: &[&str], png: &Path) {
    let o = Command::new(venv_python())
        .arg(repo().join("analysis").join(script))
        .args(args)
        .args(extra)
        .arg("-o")
        .arg(png)
        .env("MPLBACKEND", "Agg")
        .output()
        .expect("running an analysis script");
    assert!(o.status.success(), "{}", describe(script, &o));
    let bytes = std::fs::read(png).unwrap_or_else(|e| panic!("{script} wrote no {}: {e}", png.display()));
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{} is not a PNG", png.display());
    assert!(bytes.len() > 10_000, "{} is suspiciously small ({} bytes)", png.display(), bytes.len());
}

#[test]
fn rate_run_file_meets_the_contract_in_h5py() {
    let dir = Scratch::new("h5py-rate");
    let run = spikenav_run("models/rate.toml", 3, 7, &dir.0.join("rate.h5"), &[]);
    check_with_h5py(&run);
}

#[test]
fn spiking_run_file_with_spikes_meets_the_contract_and_draws_a_raster() {
    let dir = Scratch::new("h5py-spiking");
    let run = spikenav_run("models/spiking.toml", 3, 7, &dir.0.join("spiking.h5"), &["--record-spikes", "1,3"]);
    // SONATA groups, the enum `sorting`, sorted timestamps, phase times: all checked by h5py.
    check_with_h5py(&run);
    // libsonata, the SONATA reference reader, reads the same spikes with sorting by_time.
    let o = Command::new(venv_python()).arg(repo().join("analysis/check_sonata.py")).arg(&run).output().unwrap();
    assert!(o.status.success(), "{}", describe("check_sonata.py", &o));
    assert_draws_png("raster.py", &[&run], &["--trial", "3"], &dir.0.join("raster.png"));
}

#[test]
fn fig2_draws_a_png_from_rate_run_files() {
    let dir = Scratch::new("fig2-rate");
    let runs = dir.0.join("exp/runs");
    for seed in [1, 2] {
        spikenav_run("models/rate.toml", 3, seed, &runs.join(format!("rate_s{seed}.h5")), &[]);
    }
    // An experiment folder stands for its runs/; the map after trial 1 is stored by default.
    assert_draws_png("fig2.py", &[&dir.0.join("exp")], &["--map-trial", "1"], &dir.0.join("fig2.png"));
}

/// Write a synthetic file in one of the documented layouts (`analysis/synthetic.py`).
fn synthetic(what: &str, out: &Path, extra: &[&str]) -> PathBuf {
    let o = Command::new(venv_python())
        .arg(repo().join("analysis/synthetic.py"))
        .arg(what)
        .arg(out)
        .args(extra)
        .output()
        .expect("running analysis/synthetic.py");
    assert!(o.status.success(), "{}", describe(&format!("synthetic.py {what}"), &o));
    out.to_path_buf()
}

#[test]
fn analysis_scripts_draw_from_synthetic_files_in_the_documented_layouts() {
    let dir = Scratch::new("synthetic");
    let spk = synthetic("spiking-run", &dir.0.join("spiking.h5"), &["--trials", "3"]);
    check_with_h5py(&spk);
    assert_draws_png("raster.py", &[&spk], &["--trial", "3"], &dir.0.join("raster.png"));
    let val = synthetic("validation", &dir.0.join("validate.h5"), &[]);
    assert_draws_png("compare.py", &[&val], &[], &dir.0.join("compare.png"));
    let sum = synthetic("summary", &dir.0.join("summary.h5"), &[]);
    assert_draws_png("tau_sweep.py", &[&sum], &[], &dir.0.join("tau.png"));
}

#[test]
fn check_runfile_rejects_a_string_sorting_attribute_and_unsorted_spikes() {
    let dir = Scratch::new("bad-sonata");
    let spk = synthetic("spiking-run", &dir.0.join("bad.h5"), &["--trials", "2"]);
    let corrupt = "import h5py, sys\n\
                   f = h5py.File(sys.argv[1], 'a')\n\
                   g = f['spikes/action_cells']\n\
                   del g.attrs['sorting']\n\
                   g.attrs['sorting'] = 'by_time'\n\
                   t = f['spikes/place_cells/timestamps']\n\
                   t[...] = t[()][::-1]\n\
                   f.close()\n";
    let o = Command::new(venv_python()).args(["-c", corrupt]).arg(&spk).output().expect("python");
    assert!(o.status.success(), "{}", describe("corrupting the file", &o));
    let o = Command::new(venv_python())
        .arg(repo().join("analysis/check_runfile.py"))
        .arg(&spk)
        .output()
        .expect("running check_runfile.py");
    assert_eq!(o.status.code(), Some(1), "{}", describe("check_runfile.py on a broken file", &o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("expected an HDF5 enum"), "{err}");
    assert!(err.contains("timestamps decrease"), "{err}");
}

/// `analysis/timing.py` (the timing figure of docs/mechanisms.md) reads a run file's measured
/// bump and evaluates the silent pairing's credit against τ_+ in closed form; that must be the
/// calibration's own κ: its credit at τ_+ 5 ms over the run's 20 ms equals the κ that spikenav
/// computes for a τ_+ 5 ms run over the default's (τ_+ does not change the bump, so both use the
/// same measurement). And the share of the credit written by time s grows with s.
#[test]
fn the_timing_figure_reads_the_calibrations_credit_against_tau_plus() {
    let dir = Scratch::new("timing");
    let kappa = |extra: &[&str], name: &str| {
        let run = spikenav_run("models/spiking.toml", 1, 7, &dir.0.join(name), extra);
        let f = hdf5::File::open(&run).unwrap();
        (run, f.attr("kappa").unwrap().read_scalar::<f64>().unwrap())
    };
    let (run, k20) = kappa(&[], "tau20.h5");
    let (_, k5) = kappa(&["--set", "spiking.tau_plus_ms=5"], "tau5.h5");
    let png = dir.0.join("timing.png");
    assert_draws_png("timing.py", &[&run], &["--table"], &png);
    let o = Command::new(venv_python())
        .arg(repo().join("analysis/timing.py"))
        .arg(&run)
        .args(["--table", "-o"])
        .arg(&png)
        .env("MPLBACKEND", "Agg")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let row = |label: &str| -> Vec<f64> {
        let line =
            text.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no `{label}` row in:\n{text}"));
        line.split('|').filter_map(|c| c.trim().parse::<f64>().ok()).collect()
    };
    let credit = row("| credit / at the run's τ+");
    assert_eq!(credit.len(), 5, "credit row: {credit:?}");
    let (at5, at20) = (credit[0], credit[2]);
    assert!((at20 - 1.0).abs() < 1e-9, "credit at the run's own τ+ is not 1: {at20}");
    assert!(
        (at5 / (k5 / k20) - 1.0).abs() < 0.01,
        "timing.py's credit at τ+ 5 ms {at5:.4} vs the calibration's κ ratio {:.4}",
        k5 / k20
    );
    let share = row("| share of one pairing's credit");
    assert!(share.windows(2).all(|w| w[0] < w[1]) && share.iter().all(|&x| x > 0.0 && x <= 1.0), "shares {share:?}");
}
