//! Synapse monitors (`[recording.synapses]`, `--record-synapses`): the samples are the true
//! tags and weights at each phase boundary, and a run with monitors is bit-identical in
//! everything else to one without.

mod common;

use common::{run_ok, s, scratch, spiking_model};
use spikenav::config::SynapseMonitorConfig;
use spikenav::rng::RunId;
use spikenav::spiking::SpikingAgent;
use spikenav::task::run_trials;
use spikenav::task::{Agent, Outcome, WeightsView};
use spikenav::task::{MemoryRecorder, Recorder};

/// What the observer read at one phase boundary, after forcing every deferred update to run.
struct Seen {
    t_ms: f64,
    boundary: u8,
    trial: u32,
    /// None where a direct reward cleared the tags before the observer could look (clearing
    /// also moves the weights in the decaying-dopamine mode: the dopamine still to come is
    /// applied to the tags as they are).
    tags: Option<Vec<f64>>,
    weights: Option<Vec<f64>>,
}

/// Drives a spiking agent and reads its synapses at the monitors' boundaries from outside:
/// after `evaluate` (the generalisation start), after `act` (its end) and after `learn` (the
/// dopamine). A navigation-map evaluation first syncs the synapse object (it has its own cells
/// and stream), so what is read is the stored state with nothing deferred.
struct Observer {
    inner: SpikingAgent,
    trial: u32,
    seen: Vec<Seen>,
}

impl Observer {
    fn look(&mut self, boundary: u8, cleared: bool) {
        self.inner.greedy_direction([10.0, 10.0]);
        let tags = (!cleared).then(|| self.inner.tags().to_vec());
        let weights = (!cleared).then(|| self.inner.weights().data.into_owned());
        self.seen.push(Seen { t_ms: self.inner.now_ms(), boundary, trial: self.trial, tags, weights });
    }
}

impl Agent for Observer {
    fn begin_trial(&mut self, trial: usize, record_spikes: bool, rec: &mut dyn Recorder) {
        self.trial = trial as u32;
        self.inner.begin_trial(trial, record_spikes, rec);
    }
    fn evaluate(&mut self, position: [f64; 2], rec: &mut dyn Recorder) -> Option<f64> {
        let a = self.inner.evaluate(position, rec);
        self.look(0, false);
        a
    }
    fn act(&mut self, a_x: f64, rec: &mut dyn Recorder) -> f64 {
        let a = self.inner.act(a_x, rec);
        self.look(1, false);
        a
    }
    fn learn(&mut self, outcome: &Outcome, rec: &mut dyn Recorder) -> f64 {
        let d = self.inner.learn(outcome, rec);
        self.look(2, outcome.direct_reward);
        d
    }
    fn greedy_direction(&mut self, position: [f64; 2]) -> Option<f64> {
        self.inner.greedy_direction(position)
    }
    fn weights(&self) -> WeightsView<'_> {
        self.inner.weights()
    }
    fn finish(&mut self, rec: &mut dyn Recorder) {
        self.inner.finish(rec);
    }
}

#[test]
fn monitor_samples_equal_the_synapses_the_model_holds() {
    // Deferred pulse mode (the default) and the eager one (decaying dopamine with LTD).
    monitor_samples_equal_the_model(&[]);
    monitor_samples_equal_the_model(&["spiking.dopamine=decaying", "spiking.a_minus=0.3"]);
}

fn monitor_samples_equal_the_model(extra: &[&str]) {
    let mut cfg = spiking_model(&[&["task.max_steps=40", "recording.map_trials=[]"], extra].concat());
    let (n_ac, n_pc) = (cfg.action_cells.n_ac, cfg.place_cells.n_per_side.pow(2));
    let explicit = [[0usize, 0usize], [36, 210]];
    cfg.recording.synapses =
        Some(SynapseMonitorConfig { pairs: explicit.to_vec(), strongest: 5, tag_field: true, trials: vec![1, 3] });
    cfg.validate().unwrap();
    let run = RunId::new(11, 0);
    let mut agent = Observer { inner: SpikingAgent::new(&cfg, run), trial: 0, seen: Vec::new() };
    let mut rec = MemoryRecorder::new();
    run_trials(&cfg, run, 3, &mut agent, &mut rec, |_| {});
    let m = rec.synapses.expect("the monitors report at the end of the run");

    let seen: Vec<&Seen> = agent.seen.iter().filter(|x| x.trial != 2).collect();
    assert_eq!(m.samples(), seen.len(), "three samples per step of trials 1 and 3");
    assert!(m.trial.contains(&1) && m.trial.contains(&3) && !m.trial.contains(&2));
    let k = m.pairs.len();
    assert_eq!(k, explicit.len() + 5);
    assert_eq!(&m.pairs[..2], &[[0, 0], [36, 210]]);

    // The strongest 5: the largest tags at the end of the first generalisation phase.
    let first_end = seen.iter().find(|x| x.boundary == 1).unwrap().tags.as_ref().unwrap();
    let mut order: Vec<usize> = (0..n_ac * n_pc).filter(|&q| q != 0 && q != 36 * n_pc + 210).collect();
    order.sort_by(|&a, &b| first_end[b].total_cmp(&first_end[a]).then(a.cmp(&b)));
    let strongest: Vec<[u64; 2]> = order[..5].iter().map(|&q| [(q / n_pc) as u64, (q % n_pc) as u64]).collect();
    assert_eq!(&m.pairs[2..], &strongest[..]);
    assert!(first_end[order[0]] > 0.0, "the first bump tagged some synapses");

    let field = m.tag_field.as_ref().expect("tag field recorded");
    let (mut tags_checked, mut nonzero_w) = (0, 0);
    for (s, x) in seen.iter().enumerate() {
        assert_eq!(m.time_ms[s].to_bits(), x.t_ms.to_bits(), "sample {s}: time");
        assert_eq!(m.boundary[s], x.boundary, "sample {s}: boundary");
        assert_eq!(m.trial[s], x.trial, "sample {s}: trial");
        for (p, &[i, j]) in m.pairs.iter().enumerate() {
            let q = i as usize * n_pc + j as usize;
            if let (Some(t), Some(w)) = (&x.tags, &x.weights) {
                assert_eq!(m.weight[s * k + p].to_bits(), w[q].to_bits(), "sample {s}: weight of {i}←{j}");
                nonzero_w += usize::from(w[q] != 0.0);
                assert_eq!(m.tag[s * k + p].to_bits(), t[q].to_bits(), "sample {s}: tag of {i}←{j}");
                tags_checked += 1;
            }
        }
        if let Some(t) = &x.tags {
            for j in 0..n_pc {
                let sum = (0..n_ac).fold(0.0, |acc, i| acc + t[i * n_pc + j]);
                assert_eq!(field[s * n_pc + j].to_bits(), sum.to_bits(), "sample {s}: tag field at {j}");
            }
        }
    }
    assert!(tags_checked > 100 && nonzero_w > 0, "{tags_checked} tags checked, {nonzero_w} nonzero weights");
    // `step` is the /steps row: consecutive steps, three samples each.
    let rows: Vec<u64> = m.step.iter().step_by(3).copied().collect();
    let trial_of_row: Vec<u32> = rows.iter().map(|&r| rec.steps[r as usize].trial).collect();
    assert_eq!(trial_of_row, m.trial.iter().step_by(3).copied().collect::<Vec<_>>());
}

#[test]
fn a_run_with_monitors_is_bit_identical_to_one_without() {
    let dir = scratch("synapse-monitor-identical");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let (a, b) = (dir.join("plain.h5"), dir.join("monitored.h5"));
    let common = ["run", model, "--trials", "3", "--seed", "5", "--record-spikes", "2", "--set", "task.max_steps=60"];
    run_ok(&[&common[..], &["--out", s(&a)]].concat());
    run_ok(
        &[&common[..], &["--record-synapses", "strongest:4,3:100,field", "--synapse-trials", "1,2", "--out", s(&b)]]
            .concat(),
    );

    let f = hdf5::File::open(&b).unwrap();
    let pairs = f.dataset("synapses/pairs").unwrap().read_2d::<u64>().unwrap();
    assert_eq!(pairs.dim(), (5, 2));
    assert_eq!(f.dataset("synapses/tag_field").unwrap().shape()[1], 400);
    let m = f.dataset("synapses/time_ms").unwrap().shape()[0];
    assert_eq!(f.dataset("synapses/tag").unwrap().shape(), vec![m, 5]);
    drop(f);
    // Remove the monitors' group: what remains must equal the plain run but for the model text.
    // (The attribute digests list the removed group's attributes: they go too, in both.)
    let fb = hdf5::File::open_rw(&b).unwrap();
    fb.unlink("synapses").unwrap();
    fb.delete_attr(spikenav::record::h5::ATTRIBUTE_DIGESTS).unwrap();
    drop(fb);
    let ignore = spikenav::experiment::compare::Ignore { always: &["attribute_digests"], where_a_lacks: &[] };
    let diffs = spikenav::experiment::compare::compare_files_except(&a, &b, &ignore).unwrap();
    assert_eq!(diffs, vec!["/@model: values differ".to_string()], "{}", diffs.join("\n"));
}

#[test]
fn bad_monitor_specs_name_the_field_and_range() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let err = |spec: &str| {
        let o = common::spikenav().args(["run", model, "--trials", "1", "--record-synapses", spec]).output().unwrap();
        assert!(!o.status.success(), "{spec} accepted");
        common::stderr(&o)
    };
    let e = err("72:0");
    assert!(e.contains("recording.synapses.pairs (action cell)") && e.contains("72") && e.contains("n_ac = 72"), "{e}");
    let e = err("0:400");
    assert!(e.contains("place cell") && e.contains("400"), "{e}");
    let e = err("strongest:x");
    assert!(e.contains("strongest:x") && e.contains("I:J"), "{e}");
    let rate = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let o = common::spikenav().args(["run", rate, "--trials", "1", "--record-synapses", "field"]).output().unwrap();
    assert!(!o.status.success() && common::stderr(&o).contains("only in spiking models"));
}
