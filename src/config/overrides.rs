//! `--set key.path=value`: the same names as the TOML file, the same validation afterwards.

use super::ConfigError;

/// Set `key.path` in a parsed TOML document to `value` (parsed as a TOML value; bare words
/// become strings). The key must already exist, so a typo is an error rather than a silent no-op.
pub fn apply_override(doc: &mut toml::Value, assignment: &str) -> Result<(), ConfigError> {
    let (path, raw) = assignment
        .split_once('=')
        .ok_or_else(|| ConfigError::Override(assignment.into(), "expected key.path=value".into()))?;
    let path = path.trim();
    let value = parse_value(raw.trim()).map_err(|e| ConfigError::Override(path.trim().into(), e))?;
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = doc;
    for (i, key) in keys.iter().enumerate() {
        let table = node
            .as_table_mut()
            .ok_or_else(|| ConfigError::Override(path.into(), format!("`{}` is not a table", keys[..i].join("."))))?;
        if i + 1 == keys.len() {
            match table.get_mut(*key) {
                Some(slot) => {
                    *slot = coerce(slot, value);
                    return Ok(());
                }
                None => {
                    let hint = super::renamed_key(path).map_or(String::new(), |new| format!(" ({new})"));
                    return Err(ConfigError::Override(path.into(), format!("no such key `{path}` in the model{hint}")));
                }
            }
        }
        node = table
            .get_mut(*key)
            .ok_or_else(|| ConfigError::Override(path.into(), format!("no such section `{}`", keys[..=i].join("."))))?;
    }
    Err(ConfigError::Override(path.into(), "empty key".into()))
}

/// A TOML value, or a bare word as a string; a number too large for a 64-bit float
/// (`1e400`, which TOML refuses) is an error saying so rather than a string.
fn parse_value(raw: &str) -> Result<toml::Value, String> {
    if let Some(v) = toml::from_str::<toml::Table>(&format!("v = {raw}")).ok().and_then(|mut t| t.remove("v")) {
        return Ok(v);
    }
    match raw.parse::<f64>() {
        Ok(x) if !x.is_finite() => {
            Err(format!("the value {raw} overflows a 64-bit float: allowed finite numbers, |x| ≤ {:e}", f64::MAX))
        }
        _ => Ok(toml::Value::String(raw.to_string())),
    }
}

/// An integer given for a float field (`--set learning.eta=1`) is taken as that float.
fn coerce(old: &toml::Value, new: toml::Value) -> toml::Value {
    match (old, &new) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        _ => new,
    }
}
