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

    /// The error without the file it came from.
    pub fn innermost(&self) -> &ConfigError {
        match self {
            ConfigError::InFile { inner, .. } => inner.innermost(),
            e => e,
        }
    }

    /// The field (dotted key) the error names, where it names one: the key of an out-of-range
    /// value or of a `--set` override that could not be applied.
    pub fn field(&self) -> Option<&str> {
        match self.innermost() {
            ConfigError::OutOfRange { field, .. } | ConfigError::Override(field, _) => Some(field),
            _ => None,
        }
    }

    /// The refused value, as the message shows it (out-of-range errors).
    pub fn value(&self) -> Option<&str> {
        match self.innermost() {
            ConfigError::OutOfRange { value, .. } => Some(value),
            _ => None,
        }
    }

    /// What the field allows (out-of-range errors), or why an override failed.
    pub fn allowed(&self) -> Option<&str> {
        match self.innermost() {
            ConfigError::OutOfRange { allowed, .. } => Some(allowed),
            ConfigError::Override(_, why) => Some(why),
            _ => None,
        }
    }

    /// Prefix the error with the file it came from.
    pub fn in_file(self, path: &Path) -> Self {
        ConfigError::InFile { file: path.display().to_string(), inner: Box::new(self) }
    }
}

/// A number as messages show it: plain (`0.03`, `-1`, `448.142`) unless very large or very
/// small (`1e300`), so an error stays one readable line.
pub fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `Ok` when `ok` and `value` is finite, else an `OutOfRange` naming `field`, `value` and
/// `allowed`. Every range check of the crate goes through here, so NaN and ±inf are refused for
/// every numeric parameter whatever its own condition says (`x > 0` holds for +inf); a
/// parameter that gives inf a meaning must say so in [`INFINITE_ALLOWED`] and be checked with
/// [`check_allowing_inf`].
pub fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), ConfigError> {
    if ok && value.is_finite() {
        Ok(())
    } else if ok && !value.is_nan() {
        Err(ConfigError::out_of_range(field, &fmt_num(value), &format!("{allowed}, and finite")))
    } else {
        Err(ConfigError::out_of_range(field, &fmt_num(value), allowed))
    }
}

/// [`check`] for a parameter listed in [`INFINITE_ALLOWED`]: ±inf passes when `ok` says so,
/// NaN never does.
pub fn check_allowing_inf(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), ConfigError> {
    debug_assert!(INFINITE_ALLOWED.contains(&field), "{field} is not in INFINITE_ALLOWED");
    if ok && !value.is_nan() {
        Ok(())
    } else {
        Err(ConfigError::out_of_range(field, &format!("{value}"), allowed))
    }
}

/// Keys (dotted, as `--set` names them) whose documentation gives ±inf a meaning, so the
/// deserialisation-level refusal of non-finite numbers lets them through. None today: add a key
/// here only together with the sentence in its doc comment that says what inf means.
pub const INFINITE_ALLOWED: &[&str] = &[];

/// Refuse every NaN and ±inf anywhere in a parsed TOML document (model, experiment or protocol
/// file, after `--set`), naming its dotted key (`place_cells.spacing_cm`, `axis[0].to`). This
/// runs before the document is turned into structs, so a parameter added tomorrow is covered
/// without a line of its own; keys in [`INFINITE_ALLOWED`] may be ±inf (never NaN).
pub fn reject_non_finite(doc: &toml::Value) -> Result<(), ConfigError> {
    fn walk(path: &mut String, v: &toml::Value) -> Result<(), ConfigError> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => {
                let allowed = !x.is_nan() && INFINITE_ALLOWED.contains(&path.as_str());
                if allowed {
                    Ok(())
                } else {
                    Err(ConfigError::out_of_range(path, &format!("{x}"), "a finite number (NaN and ±inf are refused)"))
                }
            }
            toml::Value::Table(t) => {
                for (k, x) in t {
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(k);
                    walk(path, x)?;
                    path.truncate(len);
                }
                Ok(())
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    let len = path.len();
                    path.push_str(&format!("[{i}]"));
                    walk(path, x)?;
                    path.truncate(len);
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
    walk(&mut String::new(), doc)
}
