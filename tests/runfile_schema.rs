//! The run-file schema read back: what a run reports to a `MemoryRecorder` is exactly what
//! `RunFileReader::read_all` gives back from the run file of the same run (every record type:
//! trials, steps, the spiking and shadow step records, the spiking constants, maps, weights,
//! the shadow's final state, synapse monitors), so the writer and the reader of
//! `record::schema` agree field by field.

mod common;

use common::scratch;
use spikenav::config::ModelConfig;
use spikenav::rate::RateAgent;
use spikenav::record::{RunFile, RunFileReader};
use spikenav::rng::RunId;
use spikenav::shadow::ShadowAgent;
use spikenav::task::{run_trials, Agent, MemoryRecorder, Recorder};

fn run(cfg: &ModelConfig, shadow: bool, rec: &mut dyn Recorder) {
    let id = RunId::new(11, 2);
    let mut agent: Box<dyn Agent> =
        if shadow { Box::new(ShadowAgent::new(cfg, id)) } else { Box::new(RateAgent::new(cfg, id)) };
    run_trials(cfg, id, 3, agent.as_mut(), rec, |_| {}).into_result().expect("the run converges");
}

/// Equal through the printed form: bit for bit, NaN (an undefined a^o) equal to NaN.
fn same(a: &MemoryRecorder, b: &MemoryRecorder) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn round_trip(name: &str, cfg: &ModelConfig, shadow: bool) -> MemoryRecorder {
    let path = scratch(name).join("run.h5");
    let mut file = RunFile::create(&path, cfg, 11, 2).unwrap();
    run(cfg, shadow, &mut file);
    file.finish().unwrap();
    let mut memory = MemoryRecorder::new();
    run(cfg, shadow, &mut memory);
    let back = RunFileReader::open(&path).unwrap().read_all().unwrap();
    assert!(same(&memory, &back), "{name}: read back differs\nmemory: {memory:?}\nfile:   {back:?}");
    back
}

#[test]
fn a_spiking_shadow_run_reads_back_as_it_was_reported() {
    let mut cfg = common::spiking_model(&["recording.map_trials=[1, 2]"]);
    let monitors = spikenav::api::run::parse_synapse_monitors(None, "strongest:3,field", None).unwrap();
    cfg.recording.synapses = Some(monitors);
    let back = round_trip("schema-spiking-shadow", &cfg, true);
    // Every record type is there (a reader that skipped one would pass the comparison above
    // only if the writer skipped it too).
    let n = back.steps.len();
    assert!(n > 0 && back.trials.len() == 3);
    assert_eq!((back.spiking_steps.len(), back.shadow_steps.len()), (n, n));
    assert!(back.spiking_run.is_some() && back.shadow_final.is_some() && back.synapses.is_some());
    assert_eq!(back.maps.len(), 3, "maps after trials 1, 2 and the final one");
}

#[test]
fn a_rate_run_reads_back_without_spiking_records() {
    let back = round_trip("schema-rate", &common::rate_model_config(&["recording.map_trials=[2]"]), false);
    assert!(back.spiking_steps.is_empty() && back.shadow_steps.is_empty() && back.spiking_run.is_none());
    assert_eq!(back.maps.len(), 2);
    assert!(back.final_weights.is_some());
}
