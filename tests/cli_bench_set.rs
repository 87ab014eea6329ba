//! `spikenav bench --set`: an override of the model file reaches the workload's neurons (the
//! action cells spike differently with another τ_m) and a mistyped key is refused by name.

mod common;

use common::{run_ok, spikenav, stdout};

fn ac_spikes(extra: &[&str]) -> u64 {
    let mut args = vec!["bench", "--json", "--seconds", "1", "--repeat", "1"];
    args.extend(extra);
    let json: serde_json::Value = serde_json::from_str(&stdout(&run_ok(&args))).unwrap();
    json["ops"]["ac_spikes"].as_u64().unwrap()
}

#[test]
fn bench_set_changes_the_neurons_and_names_a_bad_key() {
    let default = ac_spikes(&[]);
    assert_eq!(ac_spikes(&["--set", "spiking.tau_m_ms=20"]), default, "the default τ_m set again changes nothing");
    assert_ne!(ac_spikes(&["--set", "spiking.tau_m_ms=10"]), default);
    let o = spikenav().args(["bench", "--seconds", "1", "--set", "spiking.tau_m=10"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `spiking.tau_m_ms`?"));
}
