use std::path::Path;

/// Why a model or experiment file was refused. Every variant names the field.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ConfigError {
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange { field: String, value: String, allowed: String },
    #[error("{0}")]
    Parse(String),
    #[error("missing [{0}]: {1}")]
    Missing(String, String),
    #[error("--set {0}: {1}")]
    Override(String, String),
    #[error("{0}")]
    Io(String),
    #[error("{file}: {inner}")]
    InFile { file: String, inner: Box<ConfigError> },
}

impl ConfigError {
    /// `field = value` is outside `allowed`.
    pub fn out_of_range(field: &str, value: &str, allowed: &str) -> Self {
        ConfigError::OutOfRange { field: field.into(), value: value.into(), allowed: allowed.into() }
    }

    /// Prefix the error with the file it came from.
    pub fn in_file(self, path: &Path) -> Self {
        ConfigError::InFile { file: path.display().to_string(), inner: Box::new(self) }
    }
}

/// `Ok` when `ok`, else an `OutOfRange` naming `field`, `value` and `allowed`.
pub fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), ConfigError> {
    if ok && !value.is_nan() {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, &format!("{value}"), allowed))
    }
}
