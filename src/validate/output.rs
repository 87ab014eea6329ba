//! `spikenav validate --out FILE.h5`: the figures as attributes of `/validation` and the
//! series behind them as datasets (layout: `analysis/VALIDATION_LAYOUT.md`). Written to a
//! temporary name and renamed when complete.

use super::figures::trials_to_criterion_text;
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
) -> Result<()> {
    write_file(path, |f| {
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
        write_vec(&g1, "corr", &s.v1_corr)?;
        write_vec(&g1, "trial", &s.v1_trial)?;
        write_vec(&ensure_group(f, "validation/v2")?, "angle_deg", &s.v2_angle_deg)?;
        let g3 = ensure_group(f, "validation/v3")?;
        write_vec(&g3, "offset_deg", &s.v3_offset_deg)?;
        write_vec(&g3, "rate_hz", &s.v3_rate_hz)?;
        write_vec(&g3, "centre_err_deg", &s.v3_centre_err_deg)?;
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
