//! The trace lab (docs/model.md §8): a protocol file (`protocols/*.toml`) drives one or a few plastic
//! synapses with the network's own plasticity code; the result is the traces and Δw of each
//! variant at each sweep value.

use crate::lab::{self, Protocol, VariantResult};
use anyhow::Result;
use std::path::Path;

/// A protocol's results.
#[derive(Debug, Clone)]
pub struct ProtocolResult {
    pub protocol: Protocol,
    /// The resolved protocol (overrides applied) as a TOML document.
    pub document: toml::Value,
    /// The swept key and its values (`None`: one run per variant).
    pub sweep: Option<(String, Vec<f64>)>,
    /// Per variant: its traces, one per sweep value (`traces[k].delta_w`, `.c`, `.w`, …).
    pub variants: Vec<VariantResult>,
}

/// Load the protocol file `path` with `key=value` overrides and run every variant.
pub fn protocol(path: &Path, overrides: &[String]) -> Result<ProtocolResult> {
    let (p, document) = Protocol::load(path, overrides)?;
    let variants = lab::run_all(&p)?;
    let sweep = p.sweep.as_ref().map(|s| (s.key.clone(), s.values.clone()));
    Ok(ProtocolResult { protocol: p, document, sweep, variants })
}

impl ProtocolResult {
    /// Write the traces and Δw to the new HDF5 file `out` (the command line's `--out`); an
    /// existing `out` is refused ([`Self::save_to`] with `force` replaces it).
    pub fn save(&self, out: &Path) -> Result<()> {
        self.save_to(out, false)
    }

    /// [`Self::save`] under the output rule ([`crate::api::check_output`]): an existing `out`
    /// is replaced only with `force`, once the new file is complete.
    pub fn save_to(&self, out: &Path, force: bool) -> Result<()> {
        crate::record::output::check_output(out, "out", force)?;
        let text = toml::to_string(&self.document)?;
        let sweep = self.sweep.as_ref().map(|(k, v)| (k.as_str(), v.as_slice()));
        lab::output::write(out, &self.protocol.name, &text, sweep, &self.variants, force)
    }
}
