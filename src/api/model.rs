//! Loading a model: a model file (`models/*.toml`) with `key.path=value` overrides, the same
//! parsing, validation and error text as the command line's `--set`.

use crate::config::ModelConfig;
use std::path::{Path, PathBuf};

/// Why a model (or experiment, or protocol) was refused. [`ModelError::field`],
/// [`ModelError::value`] and [`ModelError::allowed`] carry the parts of an out-of-range error
/// (`learning.eta = -1 is out of range: allowed > 0`); its `Display` is the command line's
/// message.
pub type ModelError = crate::config::ConfigError;

/// A validated model: what `spikenav run MODEL.toml --set …` would run.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    config: ModelConfig,
    source: Option<PathBuf>,
}

impl Model {
    /// Read `path` and apply `overrides` (each `key.path=value`, the key as in the file, e.g.
    /// `learning.tau_c_ms=1000`; the key must exist). Errors name the file and the field.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ModelError> {
        Ok(Self { config: ModelConfig::load(path, overrides)?, source: Some(path.to_path_buf()) })
    }

    /// A model from TOML text (the `model` attribute of a run file, a string built in code).
    pub fn from_toml(text: &str, overrides: &[String]) -> Result<Self, ModelError> {
        Ok(Self { config: ModelConfig::from_toml_str(text, overrides)?, source: None })
    }

    /// A model from a configuration built in code (validated again here).
    pub fn from_config(config: ModelConfig) -> Result<Self, ModelError> {
        config.validate()?;
        Ok(Self { config, source: None })
    }

    /// Every parameter, typed.
    pub fn config(&self) -> &ModelConfig {
        &self.config
    }

    /// The file the model was loaded from, if any.
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }

    /// "rate" or "spiking".
    pub fn kind(&self) -> &'static str {
        self.config.kind_name()
    }

    /// The resolved model as TOML (what a run file stores in its `model` attribute).
    pub fn to_toml(&self) -> String {
        self.config.to_toml_string()
    }

    /// How errors name the model: its file, or "the model".
    pub(crate) fn name(&self) -> String {
        self.source.as_ref().map_or_else(|| "the model".to_string(), |p| p.display().to_string())
    }
}
