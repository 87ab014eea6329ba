//! What synapse monitors recorded (`/synapses/*` of a run file): tag c_ij and weight w_ij of
//! chosen PC→AC synapses, and optionally the tag field Σ_i c_ij, at each phase boundary.
//!
//! | dataset | shape | meaning |
//! |---|---|---|
//! | `pairs` | (k, 2) u64 | (action cell i, place cell j) of each monitored synapse |
//! | `time_ms` | (m,) f64 | time of each sample, on the spike clock |
//! | `boundary` | (m,) u8 | 0 = generalisation start, 1 = generalisation end, 2 = dopamine |
//! | `trial`, `step` | (m,) u32, u64 | trial (1-based); row of `/steps` (0-based) |
//! | `tag`, `weight` | (m, k) f64 | c_ij and w_ij at the sample (weights in rate-model units) |
//! | `tag_field` | (m, N_PC) f64 | Σ_i c_ij per place cell (only with `tag_field = true`) |
//!
//! The group attribute `selection` says how the pairs were chosen, `boundaries` names the codes
//! of [`Boundary`](crate::task::record::Boundary).

use super::h5::{ensure_group, read_str_attr, write_matrix, write_pairs, write_str_attr, write_vec};
use crate::task::record::SynapseRecord;
use anyhow::{ensure, Result};
use hdf5::File;

/// The group.
pub const GROUP: &str = "synapses";

/// The attribute `boundaries` of `/synapses`.
pub const BOUNDARY_NAMES: &str = "0 = generalisation start (end of the evaluation at s), \
1 = generalisation end, 2 = after the dopamine pulse for delta (end of the evaluation at s'; \
before a direct reward clears the tags)";

/// Write `/synapses/*` into the run file.
pub fn write(f: &File, r: &SynapseRecord) -> Result<()> {
    let g = ensure_group(f, GROUP)?;
    write_str_attr(&g, "selection", &r.selection)?;
    write_str_attr(&g, "boundaries", BOUNDARY_NAMES)?;
    let (m, k) = (r.samples(), r.pairs.len());
    write_pairs(&g, "pairs", &r.pairs)?;
    write_vec(&g, "time_ms", &r.time_ms)?;
    write_vec(&g, "boundary", &r.boundary)?;
    write_vec(&g, "trial", &r.trial)?;
    write_vec(&g, "step", &r.step)?;
    write_matrix(&g, "tag", m, k, &r.tag)?;
    write_matrix(&g, "weight", m, k, &r.weight)?;
    if let Some(field) = &r.tag_field {
        write_matrix(&g, "tag_field", m, r.n_pc, field)?;
    }
    Ok(())
}

/// Read `/synapses/*` back (`None` when the run had no monitors); `n_pc` is the network's
/// number of place cells, which the group itself holds only as the tag field's width.
pub fn read(f: &File, n_pc: usize) -> Result<Option<SynapseRecord>> {
    if !f.link_exists(GROUP) {
        return Ok(None);
    }
    let g = f.group(GROUP)?;
    let pairs: Vec<u64> = g.dataset("pairs")?.read_raw()?;
    let tag_field = if g.link_exists("tag_field") { Some(g.dataset("tag_field")?) } else { None };
    let r = SynapseRecord {
        pairs: pairs.chunks_exact(2).map(|p| [p[0], p[1]]).collect(),
        selection: read_str_attr(&g, "selection")?,
        time_ms: g.dataset("time_ms")?.read_raw()?,
        boundary: g.dataset("boundary")?.read_raw()?,
        trial: g.dataset("trial")?.read_raw()?,
        step: g.dataset("step")?.read_raw()?,
        tag: g.dataset("tag")?.read_raw()?,
        weight: g.dataset("weight")?.read_raw()?,
        tag_field: tag_field.map(|d| d.read_raw()).transpose()?,
        n_pc,
    };
    ensure!(r.tag.len() == r.samples() * r.pairs.len(), "/{GROUP}/tag does not match its samples and pairs");
    Ok(Some(r))
}
