//! The eligibility-trace lab (docs/model.md §8): one or a few PC→AC synapses driven by a protocol file
//! (given pre, post and dopamine events, or generators), with the *same* [`PlasticSynapses`] as
//! the network — no second implementation of the rule. Records x, y, e, c, D and w on a time
//! grid and Δw per variant and swept value. `spikenav protocol` is the command
//! ([`crate::cli::protocol`]); the file format is in [`protocol`], the HDF5 layout in [`output`].

pub mod output;
pub mod protocol;

use crate::config::spiking::DopamineMode;
use crate::config::ConfigError;
use crate::spiking::plasticity::{PlasticSynapses, StdpParams};
pub use protocol::Protocol;

/// One event of a protocol. At equal times: dopamine first, then pre, then post spikes (the
/// order of [`Kind`]).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub enum Kind {
    Dopamine(f64),
    Pre(usize),
    Post(usize),
}

impl Kind {
    fn rank(&self) -> u8 {
        match self {
            Kind::Dopamine(_) => 0,
            Kind::Pre(_) => 1,
            Kind::Post(_) => 2,
        }
    }
}

/// The events of a resolved protocol, in time order.
pub fn events(p: &Protocol) -> Vec<(f64, Kind)> {
    let mut ev = Vec::new();
    let e = &p.events;
    let cells = |list: &[usize], k: usize, n: usize| -> Vec<usize> {
        if list.is_empty() {
            (0..n).collect()
        } else {
            vec![list[k]]
        }
    };
    for (k, &t) in e.pre_ms.iter().enumerate() {
        ev.extend(cells(&e.pre_cells, k, p.n_pre).into_iter().map(|j| (t, Kind::Pre(j))));
    }
    for (k, &t) in e.post_ms.iter().enumerate() {
        ev.extend(cells(&e.post_cells, k, p.n_post).into_iter().map(|i| (t, Kind::Post(i))));
    }
    for (&t, &a) in e.dopamine_ms.iter().zip(&e.dopamine_amounts) {
        ev.push((t, Kind::Dopamine(a)));
    }
    if let Some(pair) = &p.pairing {
        for (a, b) in pair.times() {
            ev.extend((0..p.n_pre).map(|j| (a, Kind::Pre(j))));
            ev.extend((0..p.n_post).map(|i| (b, Kind::Post(i))));
        }
        if let Some(burst) = &p.dopamine_burst {
            let start = pair.end_ms() + burst.delay_ms;
            ev.extend((0..burst.n).map(|k| (start + k as f64 * 1000.0 / burst.rate_hz, Kind::Dopamine(burst.amount))));
        }
    }
    ev.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.rank().cmp(&b.1.rank())));
    ev
}

/// What one run of a protocol recorded. Matrices are row-major n_post × n_pre per grid point.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    pub time_ms: Vec<f64>,
    /// Pre traces x_j, \[time\]\[n_pre\].
    pub x: Vec<f64>,
    /// Post traces y_i, \[time\]\[n_post\].
    pub y: Vec<f64>,
    /// Precursor e_ij (\[time\]\[n_post\]\[n_pre\]; NaN for the exponential kernel, which has none).
    pub e: Vec<f64>,
    /// Tags c_ij.
    pub c: Vec<f64>,
    /// Dopamine D(t) of the decaying mode (0 in pulse mode), \[time\].
    pub d: Vec<f64>,
    /// Weights w_ij.
    pub w: Vec<f64>,
    /// w(end) − w_initial per synapse.
    pub delta_w: Vec<f64>,
    pub events: Vec<(f64, Kind)>,
}

/// Run one resolved protocol (no sweep, no variants) with the network's synapse code.
pub fn run(p: &Protocol) -> Trace {
    let rule = StdpParams::from_rule(&p.rule);
    let (n_post, n_pre) = (p.n_post, p.n_pre);
    let mut syn = PlasticSynapses::new(rule.clone(), n_post, n_pre);
    syn.keep_post_trace(true);
    syn.eta_s = p.eta_s;
    syn.set_weights(0.0, &vec![p.w_initial; n_post * n_pre]);
    let events = events(p);
    let steps = (p.duration_ms / p.record_dt_ms + 1e-9).floor() as usize;
    let mut tr = Trace { events: events.clone(), ..Trace::default() };
    let mut next = 0;
    let mut tags = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * p.record_dt_ms;
        // Events up to and including t, then the record (values just after the events at t).
        while next < events.len() && events[next].0 <= t {
            apply(&mut syn, events[next]);
            next += 1;
        }
        record(&syn, p, t, &mut tr, &mut tags);
    }
    while next < events.len() {
        apply(&mut syn, events[next]);
        next += 1;
    }
    let w_end = syn.weights_at(p.duration_ms);
    tr.delta_w = w_end.iter().map(|w| w - p.w_initial).collect();
    tr
}

fn apply(syn: &mut PlasticSynapses, (t, kind): (f64, Kind)) {
    match kind {
        Kind::Dopamine(a) => syn.dopamine(t, a),
        Kind::Pre(j) => syn.on_pre_spike(j, t, true),
        Kind::Post(i) => syn.on_post_spike(i, t, true),
    }
}

fn record(syn: &PlasticSynapses, p: &Protocol, t: f64, tr: &mut Trace, tags: &mut Vec<f64>) {
    let rule = syn.params();
    tr.time_ms.push(t);
    tr.x.extend((0..p.n_pre).map(|j| syn.pre_trace(j, t)));
    tr.y.extend((0..p.n_post).map(|i| syn.post_trace(i, t)));
    syn.tags_at_into(t, tags);
    tr.c.extend_from_slice(tags);
    for i in 0..p.n_post {
        for j in 0..p.n_pre {
            let parts = syn.tag_components_at(i, j, t);
            tr.e.push(rule.kernel.precursor(&parts, rule.tau_c_ms).unwrap_or(f64::NAN));
        }
    }
    tr.d.push(if rule.dopamine == DopamineMode::Decaying { syn.dopamine_at(t) } else { 0.0 });
    tr.w.extend(syn.weights_at(t));
}

/// One variant of a protocol run at every swept value.
#[derive(Debug, Clone)]
pub struct VariantResult {
    pub name: String,
    /// The resolved protocol of each swept value (one without a sweep).
    pub protocols: Vec<Protocol>,
    pub traces: Vec<Trace>,
}

/// Every variant × swept value of a protocol.
pub fn run_all(p: &Protocol) -> Result<Vec<VariantResult>, ConfigError> {
    let values: Vec<Option<f64>> = match &p.sweep {
        Some(s) => s.values.iter().map(|&x| Some(x)).collect(),
        None => vec![None],
    };
    p.variant_list()
        .iter()
        .map(|v| {
            let protocols = values.iter().map(|&x| p.resolve(v, x)).collect::<Result<Vec<_>, _>>()?;
            let traces = protocols.iter().map(run).collect();
            Ok(VariantResult { name: v.name.clone(), protocols, traces })
        })
        .collect()
}

/// The closed-form Δw of docs/model.md §8 for the exponential kernel and decaying dopamine: one pairing
/// (post `dt_pair_ms` after pre, LTP only), one dopamine event of size ε at `delay_ms` after the
/// post spike: `Δw = η_s ε c(t_D) τ_c τ_d/(τ_c + τ_d)` with `c(t_D) = A_+ e^{−dt/τ_+} e^{−D/τ_c}`,
/// and for D < 0 `η_s ε A_+ e^{−dt/τ_+} e^{D/τ_d} τ_c τ_d/(τ_c + τ_d)`.
#[allow(clippy::too_many_arguments)]
pub fn window_closed_form(
    a_plus: f64,
    tau_plus_ms: f64,
    tau_c_ms: f64,
    tau_d_ms: f64,
    eta_s: f64,
    epsilon: f64,
    dt_pair_ms: f64,
    delay_ms: f64,
) -> f64 {
    let c0 = a_plus * (-dt_pair_ms / tau_plus_ms).exp();
    let tau_dc = tau_c_ms * tau_d_ms / (tau_c_ms + tau_d_ms);
    let decay = if delay_ms >= 0.0 { (-delay_ms / tau_c_ms).exp() } else { (delay_ms / tau_d_ms).exp() };
    eta_s * epsilon * c0 * decay * tau_dc
}
