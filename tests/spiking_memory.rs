//! Spikes are streamed to the run file: the peak memory of a run that records every spike does
//! not grow with the length of the run.

use std::process::Command;

/// Run the spiking model recording all spikes; return (peak memory MiB, spikes in the file).
fn run(trials: usize, out: &std::path::Path) -> (f64, usize) {
    let st = Command::new(env!("CARGO_BIN_EXE_spikenav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        // A tiny learning rate keeps the agent exploring, so every trial is long (hundreds of steps).
        .args(["run", "models/spiking.toml", "--record-spikes", "all", "--set", "learning.eta=1e-6"])
        .args(["--set", "recording.map_trials=[]", "--seed", "11", "--trials", &trials.to_string(), "--out"])
        .arg(out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&st.stdout).into_owned();
    assert!(st.status.success(), "{stdout}{}", String::from_utf8_lossy(&st.stderr));
    let peak: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("peak memory ").and_then(|r| r.strip_suffix(" MiB")))
        .expect("run prints its peak memory")
        .parse()
        .unwrap();
    let f = hdf5::File::open(out).unwrap();
    let n = ["place_cells", "action_cells"]
        .iter()
        .map(|p| f.dataset(&format!("spikes/{p}/timestamps")).unwrap().shape()[0])
        .sum();
    (peak, n)
}

#[test]
fn peak_memory_does_not_grow_with_recorded_spikes() {
    let dir = std::env::temp_dir().join(format!("spikenav-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (short_mib, short_n) = run(2, &dir.join("short.h5"));
    let (long_mib, long_n) = run(60, &dir.join("long.h5"));
    // 16 bytes per spike (f64 time + u64 id) if they were held in memory.
    let held_mib = (long_n - short_n) as f64 * 16.0 / (1024.0 * 1024.0);
    eprintln!("short: {short_n} spikes, {short_mib:.1} MiB; long: {long_n} spikes, {long_mib:.1} MiB; holding the difference would take {held_mib:.1} MiB");
    assert!(held_mib > 40.0, "the long run must record many more spikes ({held_mib:.1} MiB)");
    assert!(long_mib - short_mib < 0.25 * held_mib, "peak memory grew by {:.1} MiB", long_mib - short_mib);
    std::fs::remove_dir_all(&dir).ok();
}
