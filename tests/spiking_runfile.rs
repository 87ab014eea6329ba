//! A spiking run file written by `spikenav run --record-spikes`: SONATA spike groups with
//! sorted timestamps, read back with the hdf5 crate; per-step phase boundaries; and the
//! `[spiking]` validation messages.

mod common;

use std::process::Command;

#[test]
fn run_file_has_sorted_sonata_spikes_for_the_recorded_trials() {
    let dir = std::env::temp_dir().join(format!("spikenav-spiking-runfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run.h5");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_spikenav"))
        .args(["run", model, "--trials", "3", "--seed", "4", "--record-spikes", "1,3", "--out"])
        .arg(&out)
        .args(["--set", "recording.map_trials=[]"])
        .output()
        .expect("spikenav runs");
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));

    let f = hdf5::File::open(&out).unwrap();
    let magic: u32 = f.attr("magic").unwrap().read_scalar().unwrap();
    assert_eq!(magic, 0x0A7A);
    let trial: Vec<u32> = f.dataset("steps/trial").unwrap().read_raw().unwrap();
    let eval: Vec<f64> = f.dataset("steps/eval_start_ms").unwrap().read_raw().unwrap();
    let cycle_end: Vec<f64> = f.dataset("steps/cycle_end_ms").unwrap().read_raw().unwrap();
    assert_eq!(eval.len(), trial.len());
    assert_eq!(cycle_end.len(), trial.len());
    // The time window of each trial.
    let window = |k: u32| {
        let idx: Vec<usize> = (0..trial.len()).filter(|&i| trial[i] == k).collect();
        (eval[idx[0]], cycle_end[*idx.last().unwrap()])
    };
    for (pop, n_nodes) in [("place_cells", 400u64), ("action_cells", 72u64)] {
        let g = f.group(&format!("spikes/{pop}")).unwrap();
        let t: Vec<f64> = g.dataset("timestamps").unwrap().read_raw().unwrap();
        let ids: Vec<u64> = g.dataset("node_ids").unwrap().read_raw().unwrap();
        let units: hdf5::types::VarLenUnicode =
            g.dataset("timestamps").unwrap().attr("units").unwrap().read_scalar().unwrap();
        assert_eq!(units.as_str(), "ms");
        assert_eq!(t.len(), ids.len());
        assert!(!t.is_empty(), "{pop}: spikes recorded");
        assert!(t.windows(2).all(|w| w[0] <= w[1]), "{pop}: timestamps sorted");
        assert!(ids.iter().all(|&i| i < n_nodes), "{pop}: node ids in range");
        // Only trials 1 and 3 (trial 3's last evaluation may extend past its last cycle).
        let (a1, b1) = window(1);
        let (a3, _) = window(3);
        let (_, b2) = window(2);
        assert!(t.iter().all(|&x| (x >= a1 && x <= b1 + 1e-9) || x >= a3), "{pop}: spikes outside trials 1 and 3");
        assert!(t.iter().any(|&x| x >= a3) && t.iter().any(|&x| x <= b1), "{pop}: both trials present");
        assert!(!t.iter().any(|&x| x > b1 + 1e-9 && x < a3 && x <= b2), "{pop}: trial 2 not recorded");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn spiking_validation_names_field_value_and_range() {
    let err = |o: &str| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
        spikenav::config::ModelConfig::load(std::path::Path::new(path), &[o.to_string()]).unwrap_err().to_string()
    };
    let e = err("spiking.dt_ms=5.0");
    assert!(e.contains("spiking.dt_ms") && e.contains("5") && e.contains("tau_m_ms/10"), "{e}");
    let e = err("theta.evaluation_ms=0.05");
    assert!(e.contains("theta.evaluation_ms") && e.contains("dt_ms"), "{e}");
    let e = err("theta.generalisation_ms=50.05");
    assert!(e.contains("theta.generalisation_ms") && e.contains("whole number"), "{e}");
    let e = err("learning.tau_c_ms=-1.0");
    assert!(e.contains("learning.tau_c_ms"), "{e}");
    let e = err("spiking.baseline_rate_hz=600.0");
    assert!(e.contains("spiking.baseline_rate_hz") && e.contains("1000/t_ref_ms"), "{e}");
    let e = err("spiking.a_minus=2.0");
    assert!(e.contains("spiking.a_minus"), "{e}");
    let e = err("spiking.unknown_field=1");
    assert!(e.contains("unknown_field"), "{e}");
}

#[test]
fn bench_workload_runs_at_its_operating_point() {
    let model = spikenav::config::ModelConfig::from_toml_str(spikenav::bench::DEFAULT_MODEL, &[]).unwrap();
    let cfg = spikenav::bench::BenchConfig { seconds: 5.0, ..Default::default() };
    let r = spikenav::bench::run(&cfg, &model).unwrap();
    assert_eq!((r.n_pc, r.n_ac), (400, 72));
    assert!((25.0..=30.0).contains(&r.ac_rate_hz), "AC rate {:.1} Hz", r.ac_rate_hz);
    assert!((r.pc_spikes_per_sim_s - 1000.0).abs() < 100.0, "PC spikes/s {:.0}", r.pc_spikes_per_sim_s);
    // The operations the code counted where it did them, against what the workload asks for:
    // every step updates every membrane; every PC spike reaches every AC and every AC spike
    // every other AC (ring always on); every AC spike updates its whole tag row (plasticity
    // always on, A_- = 0); every 100 ms pulse changes every weight. Deferred work is synced
    // inside the run, so nothing is left over. Breaks if plasticity or dopamine is off.
    let o = r.ops;
    let (n_pc, n_ac) = (400u64, 72u64);
    assert_eq!(o.steps, 50_000);
    assert_eq!(o.dopamine_pulses, 50);
    assert_eq!(o.lif_updates, o.steps * n_ac, "LIF updates");
    assert_eq!(o.pc_psp_deliveries, o.pc_spikes * n_ac, "PC→AC PSP deliveries");
    assert_eq!(o.lateral_psp_deliveries, o.ac_spikes * n_ac, "ring PSP deliveries");
    assert_eq!(o.tag_updates, o.ac_spikes * n_pc, "STDP tag updates (one row per AC spike)");
    assert_eq!(o.dopamine_weight_updates, o.dopamine_pulses * n_pc * n_ac, "dopamine weight updates");
    assert_eq!(o.pc_spikes as f64, r.pc_spikes_per_sim_s * r.sim_s);
    assert_eq!(o.ac_spikes as f64, r.ac_spikes_per_sim_s * r.sim_s);
}

/// The bench workload is docs/model.md §7's whatever the model file's own network: its place cells,
/// action cells, τ_c, lateral ring (30/15/20, the workload's own) and the absence of background
/// input come from `BenchConfig`, and the builder (`simulation::spiking_network`) builds it
/// from that description. A model with another ring, background, place cells and action cells
/// gives the same operations, spike for spike; a bench that took the ring from the model file
/// would not.
#[test]
fn bench_workload_does_not_follow_the_model_files_network() {
    let text = spikenav::bench::DEFAULT_MODEL;
    let model = spikenav::config::ModelConfig::from_toml_str(text, &[]).unwrap();
    let other = [
        "spiking.ring_excitation_mv=300",
        "spiking.ring_inhibition_mv=60",
        "spiking.ring_width_deg=40",
        "spiking.background_jump_mv=5",
        "place_cells.n_per_side=7",
        "place_cells.sigma_pc_cm=9",
        "action_cells.n_ac=36",
        "learning.tau_c_ms=100",
    ]
    .map(String::from);
    let changed = spikenav::config::ModelConfig::from_toml_str(text, &other).unwrap();
    let cfg = spikenav::bench::BenchConfig { seconds: 2.0, ..Default::default() };
    let a = spikenav::bench::run(&cfg, &model).unwrap();
    let b = spikenav::bench::run(&cfg, &changed).unwrap();
    assert_eq!((b.n_pc, b.n_ac), (400, 72));
    assert_eq!(a.ops, b.ops, "the workload must not take its network from the model file");
    // The same check is not vacuous: the neurons do come from the model file.
    let slower = spikenav::config::ModelConfig::from_toml_str(text, &["spiking.tau_m_ms=30".into()]).unwrap();
    assert_ne!(a.ops, spikenav::bench::run(&cfg, &slower).unwrap().ops);
}
