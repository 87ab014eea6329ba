//! Shared helpers of the spiking tests.
#![allow(dead_code)]

use spikenav::config::ModelConfig;

/// The repository's spiking model with `overrides`.
pub fn spiking_model(overrides: &[&str]) -> ModelConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    ModelConfig::load(std::path::Path::new(path), &o).expect("models/spiking.toml loads")
}

pub fn rate_model(overrides: &[&str]) -> ModelConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    ModelConfig::load(std::path::Path::new(path), &o).expect("models/rate.toml loads")
}
