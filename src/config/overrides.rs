//! `--set key.path=value`: the same names as the TOML file, the same validation afterwards.

use super::ConfigError;

/// Set `key.path` in a parsed TOML document to `value` (parsed as a TOML value; bare words
/// become strings). The key must already exist, so a typo is an error rather than a silent
/// no-op (naming the nearest key, `nearest`); a table of `OPTIONAL_TABLES` absent from the
/// file is added with its defaults first.
pub fn apply_override(doc: &mut toml::Value, assignment: &str) -> Result<(), ConfigError> {
    let (path, raw) = assignment
        .split_once('=')
        .ok_or_else(|| ConfigError::Override(assignment.into(), "expected key.path=value".into()))?;
    let path = path.trim();
    check_key(path)?;
    let value = parse_value(raw.trim()).map_err(|e| ConfigError::Override(path.into(), e))?;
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
                    let hint = match (super::renamed_key(path), nearest(key, table)) {
                        (Some(new), _) => format!(" ({new})"),
                        (None, Some(near)) => format!(" (did you mean `{}`?)", dotted(&keys[..i], near)),
                        (None, None) => String::new(),
                    };
                    return Err(ConfigError::Override(path.into(), format!("no such key `{path}` in the model{hint}")));
                }
            }
        }
        let section = keys[..=i].join(".");
        if !table.contains_key(*key) {
            if let Some((_, defaults)) = OPTIONAL_TABLES.iter().find(|(name, _)| *name == section) {
                table.insert(key.to_string(), defaults());
            }
        }
        let near = nearest(key, table).map(|k| format!(" (did you mean `{}`?)", dotted(&keys[..i], k)));
        node = table.get_mut(*key).ok_or_else(|| {
            ConfigError::Override(path.into(), format!("no such section `{section}`{}", near.unwrap_or_default()))
        })?;
    }
    Err(ConfigError::Override(path.into(), "empty key".into()))
}

/// The defaults of an optional table, as TOML.
type TableDefaults = fn() -> toml::Value;

/// Optional tables a model file may leave out, with their defaults: `--set` creates them
/// (`--set recording.synapses.strongest=8` on a file without `[recording.synapses]`).
const OPTIONAL_TABLES: &[(&str, TableDefaults)] = &[("recording.synapses", || {
    toml::Value::try_from(super::SynapseMonitorConfig::default()).expect("the monitors' defaults are a table")
})];

/// `prefix.key`.
fn dotted(prefix: &[&str], key: &str) -> String {
    prefix.iter().copied().chain([key]).collect::<Vec<_>>().join(".")
}

/// The key of `table` a mistyped `key` most likely meant: one at most two edits away
/// (`learning.gama`), or `key` with or without a unit suffix (`learning.tau_c` for
/// `learning.tau_c_ms`).
fn nearest<'a>(key: &str, table: &'a toml::map::Map<String, toml::Value>) -> Option<&'a str> {
    let suffixed = |a: &str, b: &str| a.strip_prefix(b).is_some_and(|rest| rest.starts_with('_'));
    table
        .keys()
        .map(|k| (k.as_str(), edit_distance(key, k)))
        .filter(|&(k, d)| d <= 2 || suffixed(k, key) || suffixed(key, k))
        .min_by_key(|&(_, d)| d)
        .map(|(k, _)| k)
}

/// Levenshtein distance between `a` and `b`, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// An override's key is data, never TOML text: a dotted path of identifiers (letters, digits,
/// `_`, `-`), each part non-empty. Anything else — an `=`, a space inside, a newline, a `#`, a
/// quote — is refused naming the key, so no override can smuggle in another assignment.
fn check_key(path: &str) -> Result<(), ConfigError> {
    let ok_part = |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if path.split('.').all(ok_part) {
        return Ok(());
    }
    Err(ConfigError::Override(
        shown(path),
        "not a key: a key is a dotted path of identifiers (letters, digits, `_`, `-`), e.g. learning.tau_c_ms".into(),
    ))
}

/// `text` for an error message: escaped (a newline shows as `\n`) and cut to 80 characters.
fn shown(text: &str) -> String {
    /// Characters of an offending input an error repeats.
    const SHOWN: usize = 80;
    let esc: String = text.escape_debug().collect();
    match esc.char_indices().nth(SHOWN) {
        Some((i, _)) => format!("{}… ({} characters)", &esc[..i], text.chars().count()),
        None => esc,
    }
}

/// `raw` as exactly one TOML value (nothing before or after it), parsed as a value, never
/// spliced into a document; `None` if it is not one (an `--axis` literal must be).
pub fn toml_value(raw: &str) -> Option<toml::Value> {
    use serde::Deserialize;
    toml::Value::deserialize(toml::de::ValueDeserializer::new(raw)).ok()
}

/// One TOML value, parsed as a value (never spliced into a document, so nothing after it can
/// become another key), or a bare word (letters, digits, `_`, `-`, `.`, `/`, `:`) as a string.
/// Anything else — text after the value, a newline, a `#` or `=` in a bare word — is refused;
/// a number too large for a 64-bit float (`1e400`, which TOML refuses) is an error saying so.
pub fn parse_value(raw: &str) -> Result<toml::Value, String> {
    if let Some(v) = toml_value(raw) {
        return Ok(v);
    }
    match raw.parse::<f64>() {
        Ok(x) if !x.is_finite() => {
            Err(format!("the value {raw} overflows a 64-bit float: allowed finite numbers, |x| ≤ {:e}", f64::MAX))
        }
        _ if !raw.is_empty()
            && raw.chars().all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | ':' | '+')) =>
        {
            Ok(toml::Value::String(raw.to_string()))
        }
        _ => Err(format!(
            "the value {} is not one TOML value (a number, boolean, quoted string, array or inline table) nor a bare \
             word",
            shown(raw)
        )),
    }
}

/// An integer given for a float field (`--set learning.eta=1`) is taken as that float.
fn coerce(old: &toml::Value, new: toml::Value) -> toml::Value {
    match (old, &new) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        _ => new,
    }
}

#[cfg(test)]
mod tests {
    use super::{apply_override, edit_distance};

    fn doc() -> toml::Value {
        toml::from_str("[learning]\ntau_c_ms = 949.0\ngamma = 0.9\n[recording]\nmap_trials = [1]\n").unwrap()
    }

    fn error(assignment: &str) -> String {
        apply_override(&mut doc(), assignment).unwrap_err().to_string()
    }

    #[test]
    fn a_mistyped_key_names_the_nearest_one() {
        assert_eq!(edit_distance("gama", "gamma"), 1);
        assert!(
            error("learning.tau_c=100").contains("did you mean `learning.tau_c_ms`?"),
            "{}",
            error("learning.tau_c=1")
        );
        assert!(error("learning.gama=0.8").contains("did you mean `learning.gamma`?"));
        assert!(error("lerning.gamma=0.8").contains("did you mean `learning`?"));
        assert!(!error("learning.zzz=1").contains("did you mean"));
    }

    /// Overrides are data: a key that is not a dotted path of identifiers, or a value followed
    /// by more text (a newline and another assignment, a comment), is refused naming it, never
    /// parsed as TOML text that could set another key.
    #[test]
    fn an_override_cannot_inject_another_key() {
        let mut d = doc();
        for bad in [
            "learning.tau_c_ms=0.5\nlearning.gamma=0.1",
            "learning.tau_c_ms = 0.7 #=1",
            "learning.tau_c_ms=1 learning.gamma=0.1",
            "learning.tau_c_ms=\"a\" # x",
        ] {
            let e = apply_override(&mut d, bad).unwrap_err().to_string();
            assert!(e.contains("is not one TOML value"), "{bad:?}: {e}");
        }
        for bad in [
            "learning.gamma #",
            "learning. gamma",
            "learning.gamma\nlearning.tau_c_ms",
            "learning..gamma",
            "\"learning\".gamma",
        ] {
            let e = apply_override(&mut d, &format!("{bad}=1")).unwrap_err().to_string();
            assert!(e.contains("not a key: a key is a dotted path of identifiers"), "{bad:?}: {e}");
        }
        assert_eq!(d, doc(), "nothing was set");
        apply_override(&mut d, "learning.gamma = 0.5").unwrap();
        assert_eq!(d["learning"]["gamma"].as_float(), Some(0.5));
        apply_override(&mut d, "recording.map_trials=[1, 2]").unwrap();
        let long = format!("learning.gamma=\"{}", "x".repeat(1 << 20));
        let e = apply_override(&mut d, &long).unwrap_err().to_string();
        assert!(e.len() < 400, "an error does not echo a megabyte of input: {} bytes", e.len());
    }

    #[test]
    fn an_absent_optional_table_is_created_with_its_defaults() {
        let mut d = doc();
        apply_override(&mut d, "recording.synapses.strongest=8").unwrap();
        let synapses = &d["recording"]["synapses"];
        assert_eq!(synapses["strongest"].as_integer(), Some(8));
        assert_eq!(synapses["tag_field"].as_bool(), Some(false));
        // Only the listed tables: an unknown section is still an error.
        assert!(error("recording.other.x=1").contains("no such section `recording.other`"));
    }
}
