//! `spikenav validate --out FILE.h5`: the figures as attributes of `/validation` and the
//! series behind them as datasets (layout: `analysis/VALIDATION_LAYOUT.md`). Written to a
//! temporary name and renamed when complete.

use super::figures::trials_to_criterion_text;
use super::mutations::MutationTable;
use super::{ValidationReport, ValidationSeries};
use crate::config::ModelConfig;
use crate::record::h5::{
    ensure_group, write_attr, write_file, write_map, write_matrix, write_str_attr, write_task_attrs, write_vec,
};
use crate::record::schema::root;
use anyhow::Result;
use std::path::Path;

pub fn write(
    path: &Path,
    report: &ValidationReport,
    s: &ValidationSeries,
    cfg: &ModelConfig,
    quick: bool,
    replace: bool,
) -> Result<()> {
    write_file(path, replace, |f| {
        crate::record::h5::write_provenance(f)?;
        write_str_attr(f, root::MODEL, &cfg.to_toml_string())?;
        write_task_attrs(f, &cfg.task)?;
        let v = f.create_group("validation")?;
        write_attr(&v, "quick", u8::from(quick))?;
        write_attr(&v, "all_pass", u8::from(report.all_pass()))?;
        for fig in &report.figures {
            write_attr(&v, &fig.key, fig.value)?;
        }
        write_attr(&v, "v5_after_trial", s.v5_after_trial as u64)?;
        write_str_attr(&v, "v4_criterion", &trials_to_criterion_text())?;
        let g1 = ensure_group(f, "validation/v1")?;
        for (name, data) in [
            ("corr", &s.v1.corr),
            ("trial", &s.v1.trial),
            ("credit_ratio", &s.v1.credit_ratio),
            ("corr_after_direct_reward", &s.v1.corr_after_direct_reward),
            ("corr_replica", &s.v1.corr_replica),
            ("corr_replica_after_direct_reward", &s.v1.corr_replica_after_direct_reward),
            ("profile_offset_deg", &s.v1.offset_deg),
            ("profile_tag", &s.v1.profile_tag),
            ("profile_trace", &s.v1.profile_trace),
            ("profile_centre_err_deg", &s.v1.centre_err_deg),
        ] {
            write_vec(&g1, name, data)?;
        }
        let g2 = ensure_group(f, "validation/v2")?;
        for (name, data) in [
            ("angle_deg", &s.v2.angle_deg),
            ("replica_angle_deg", &s.v2.replica_angle_deg),
            ("err_across", &s.v2.err_across),
            ("replica_err_across", &s.v2.replica_err_across),
            ("along", &s.v2.along),
            ("rate_norm", &s.v2.rate_norm),
        ] {
            write_vec(&g2, name, data)?;
        }
        let g3 = ensure_group(f, "validation/v3")?;
        write_vec(&g3, "offset_deg", &s.v3_offset_deg)?;
        write_vec(&g3, "rate_hz", &s.v3_rate_hz)?;
        write_vec(&g3, "centre_err_deg", &s.v3_centre_err_deg)?;
        write_vec(&g3, "cue_width_deg", &s.v3_cue_width_deg)?;
        write_vec(&g3, "cue_sigma_deg", &s.v3_cue_sigma_deg)?;
        let g4 = ensure_group(f, "validation/v4")?;
        let (rows, cols) = s.v4_shape;
        for (name, data) in [
            ("latency_rate", &s.v4_latency_rate),
            ("latency_spiking", &s.v4_latency_spiking),
            ("optimal_latency", &s.v4_optimal),
        ] {
            write_matrix(&g4, name, rows, cols, data)?;
        }
        write_vec(&g4, "ttc_difference", &s.v4_ttc_difference)?;
        write_vec(&g4, "latency_spiking_over_rate", &s.v4_latency_ratio)?;
        let g5 = ensure_group(f, "validation/v5")?;
        write_vec(&g5, "map_err_trials", &s.v5_trials.iter().map(|&k| k as f64).collect::<Vec<_>>())?;
        write_matrix(
            &g5,
            "map_err_difference_deg",
            2,
            s.v5_map_err_difference[0].len(),
            &s.v5_map_err_difference.concat(),
        )?;
        let g6 = ensure_group(f, "validation/v6")?;
        write_vec(&g6, "block_first_trial", &s.v6_block_first_trial)?;
        write_vec(&g6, "undefined_rate", &s.v6_undefined_rate)?;
        write_vec(&g6, "undefined_spiking", &s.v6_undefined_spiking)?;
        write_vec(&g6, "at_baseline", &s.v6_at_baseline)?;
        write_vec(&g6, "floor_or_ceiling", &s.v6_floor_or_ceiling)?;
        for (name, map) in [("map_rate", &s.v5_map_rate), ("map_spiking", &s.v5_map_spiking)] {
            if let Some(m) = map {
                write_map(f, &format!("validation/v5/{name}"), m)?;
            }
        }
        Ok(())
    })
}

/// `spikenav validate --mutations --out FILE.h5`: per row of the table a group
/// `/mutations/NAME` (the shipped model is `shipped`) with every figure as an attribute, its
/// `all_pass`, `what` and `how`; the Markdown table as `/mutations@table`.
pub fn write_mutations(
    path: &Path,
    table: &MutationTable,
    cfg: &ModelConfig,
    quick: bool,
    replace: bool,
) -> Result<()> {
    write_file(path, replace, |f| {
        write_str_attr(f, root::SPIKENAV_VERSION, env!("CARGO_PKG_VERSION"))?;
        write_str_attr(f, root::MODEL, &cfg.to_toml_string())?;
        let m = f.create_group("mutations")?;
        write_attr(&m, "quick", u8::from(quick))?;
        write_attr(&m, "tells_every_mutation", u8::from(table.tells_every_mutation()))?;
        write_str_attr(&m, "table", &table.markdown())?;
        for row in &table.rows {
            let g = m.create_group(&row.name)?;
            write_attr(&g, "all_pass", u8::from(row.report.all_pass()))?;
            write_str_attr(&g, "what", &row.what)?;
            write_str_attr(&g, "how", &row.how)?;
            for fig in &row.report.figures {
                write_attr(&g, &fig.key, fig.value)?;
            }
        }
        Ok(())
    })
}
