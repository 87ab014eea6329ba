//! The HDF5 file of `spikenav protocol --out FILE.h5`, written as `FILE.h5.tmp` and renamed
//! when complete. Layout (every time in ms):
//!
//! - root attributes `spikenav_version`, `name`, `protocol` (the resolved protocol text, after
//!   `--set`), `sweep_key` ("" without a sweep);
//! - `/sweep_values` \[n_values\] (one NaN without a sweep), `/variant_names` \[n_variants\];
//! - `/delta_w` \[n_variants, n_values, n_post, n_pre\]: w(end) − w_initial;
//! - `/runs/<variant>/<k>/` for swept value k: `time_ms` \[T\], `x` \[T, n_pre\], `y` \[T, n_post\],
//!   `e`, `c`, `w` \[T, n_post, n_pre\] (`e` NaN for the exponential kernel), `D` \[T\], and the
//!   events `event_ms`, `event_kind` (0 dopamine, 1 pre, 2 post), `event_cell`, `event_amount`;
//!   attributes `sweep_value` and `protocol` (this run's resolved protocol).

use super::{Kind, Trace, VariantResult};
use crate::record::h5::{write_attr, write_file, write_matrix, write_str_attr, write_strings, write_vec};
use anyhow::{Context, Result};
use hdf5::{File, Group};
use ndarray::{Array3, Array4};
use std::path::Path;

fn put2(g: &Group, name: &str, v: &[f64], cols: usize) -> Result<()> {
    write_matrix(g, name, v.len() / cols.max(1), cols, v)
}

fn put3(g: &Group, name: &str, v: &[f64], n_post: usize, n_pre: usize) -> Result<()> {
    let a = Array3::from_shape_vec((v.len() / (n_post * n_pre), n_post, n_pre), v.to_vec())?;
    crate::record::h5::checked(g).with_data(&a).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

fn write_trace(g: &Group, tr: &Trace, n_post: usize, n_pre: usize) -> Result<()> {
    write_vec(g, "time_ms", &tr.time_ms)?;
    put2(g, "x", &tr.x, n_pre)?;
    put2(g, "y", &tr.y, n_post)?;
    put3(g, "e", &tr.e, n_post, n_pre)?;
    put3(g, "c", &tr.c, n_post, n_pre)?;
    put3(g, "w", &tr.w, n_post, n_pre)?;
    write_vec(g, "D", &tr.d)?;
    let t: Vec<f64> = tr.events.iter().map(|e| e.0).collect();
    let (kind, cell, amount): (Vec<u8>, Vec<u64>, Vec<f64>) = tr
        .events
        .iter()
        .map(|e| match e.1 {
            Kind::Dopamine(a) => (0u8, 0u64, a),
            Kind::Pre(j) => (1, j as u64, f64::NAN),
            Kind::Post(i) => (2, i as u64, f64::NAN),
        })
        .fold((Vec::new(), Vec::new(), Vec::new()), |mut acc, (k, c, a)| {
            acc.0.push(k);
            acc.1.push(c);
            acc.2.push(a);
            acc
        });
    write_vec(g, "event_ms", &t)?;
    write_vec(g, "event_kind", &kind)?;
    write_vec(g, "event_cell", &cell)?;
    write_vec(g, "event_amount", &amount)?;
    Ok(())
}

/// Write every variant × swept value to `path` (through a temporary name; an existing `path`
/// replaced only when `replace`).
pub fn write(
    path: &Path,
    name: &str,
    protocol_text: &str,
    sweep: Option<(&str, &[f64])>,
    results: &[VariantResult],
    replace: bool,
) -> Result<()> {
    write_file(path, replace, |f| write_to(f, name, protocol_text, sweep, results))
}

fn write_to(
    f: &File,
    name: &str,
    protocol_text: &str,
    sweep: Option<(&str, &[f64])>,
    results: &[VariantResult],
) -> Result<()> {
    crate::record::h5::write_provenance(f)?;
    write_str_attr(f, "name", name)?;
    write_str_attr(f, "protocol", protocol_text)?;
    write_str_attr(f, "sweep_key", sweep.map_or("", |s| s.0))?;
    let values: Vec<f64> = sweep.map_or(vec![f64::NAN], |s| s.1.to_vec());
    write_vec(f, "sweep_values", &values)?;
    write_strings(f, "variant_names", &results.iter().map(|v| v.name.clone()).collect::<Vec<_>>())?;
    let (n_post, n_pre) = results.first().map_or((0, 0), |v| (v.protocols[0].n_post, v.protocols[0].n_pre));
    let mut dw = Vec::new();
    for v in results {
        for tr in &v.traces {
            dw.extend_from_slice(&tr.delta_w);
        }
    }
    let a = Array4::from_shape_vec((results.len(), values.len(), n_post, n_pre), dw)?;
    crate::record::h5::checked(f).with_data(&a).create("delta_w")?;
    let runs = f.create_group("runs")?;
    for v in results {
        let gv = runs.create_group(&v.name)?;
        for (k, (p, tr)) in v.protocols.iter().zip(&v.traces).enumerate() {
            let g = gv.create_group(&k.to_string())?;
            write_attr(&g, "sweep_value", values[k])?;
            write_str_attr(&g, "protocol", &toml::to_string(p)?)?;
            write_trace(&g, tr, p.n_post, p.n_pre)?;
        }
    }
    Ok(())
}
