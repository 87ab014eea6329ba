//! `spikenav protocol PROTOCOL.toml [--out FILE.h5] [--set key=value]…`: the trace lab
//! ([`crate::lab`]) — one or a few synapses, the network's plasticity code, a protocol file.

use crate::api;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ProtocolArgs {
    /// Protocol file (protocols/*.toml).
    pub protocol: PathBuf,
    /// HDF5 file for the traces and Δw (written as FILE.tmp, renamed when complete).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing `--out` (only once the new file is complete).
    #[arg(long)]
    pub force: bool,
    /// Override a protocol key, e.g. `--set rule.tau_c_ms=500` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

pub fn run(a: ProtocolArgs) -> Result<()> {
    if let Some(out) = &a.out {
        api::check_output(out, "--out", a.force)?;
    }
    let result = api::protocol(&a.protocol, &a.set)?;
    // Written before anything is printed: a closed pipe (`… | head`) ends the process at the
    // first print, and the work must not be lost with it.
    if let Some(out) = &a.out {
        result.save_to(out, a.force)?;
    }
    let (p, results) = (&result.protocol, &result.variants);
    let key = p.sweep.as_ref().map(|s| s.key.as_str());
    let values: Vec<Option<f64>> = match &p.sweep {
        Some(s) => s.values.iter().map(|&x| Some(x)).collect(),
        None => vec![None],
    };
    println!(
        "protocol {}: {} synapse(s), {} variant(s) × {} value(s)",
        p.name,
        p.n_post * p.n_pre,
        results.len(),
        values.len()
    );
    let mut head = format!("{:>16}", key.unwrap_or("run"));
    for v in results {
        head += &format!(" {:>14} {:>8}", format!("Δw {}", v.name), "rel");
    }
    println!("{head}");
    for (k, x) in values.iter().enumerate() {
        let mut line = match x {
            Some(x) => format!("{x:>16}"),
            None => format!("{:>16}", "-"),
        };
        for v in results {
            let dw = v.traces[k].delta_w[0];
            let max = v.traces.iter().map(|t| t.delta_w[0].abs()).fold(0.0, f64::max);
            line += &format!(" {dw:>14.6e} {:>8.4}", if max > 0.0 { dw / max } else { 0.0 });
        }
        println!("{line}");
    }
    println!("(Δw of synapse (0, 0); rel = Δw / max |Δw| over the sweep)");
    if let Some(out) = &a.out {
        println!("wrote {}", out.display());
    }
    Ok(())
}
