//! The measured bump kept on disk between processes: one `spikenav run` spends a fifth of its
//! work measuring the bump (`bump::measure`), the same for every run of a model.
//!
//! An entry is keyed by exactly what the measurement depends on: the `BumpInputs` text, the
//! spikenav version and the git revision of the binary (the code that measures). A binary
//! built from a tree with uncommitted changes (revision `…-dirty`) or without a known revision
//! neither reads nor writes entries: its code is not named by its revision. The file holds the
//! key text in full (checked, not only its hash), the profile as the bit patterns of its f64s
//! (the run file's `/calibration` is bit-identical to a fresh measurement) and a checksum; an
//! entry that does not parse, names another key or fails the checksum is ignored and the
//! measurement redone (and written again). Writes go to a temporary name in the same directory
//! and are renamed into place, so a reader never sees half an entry, and concurrent writers of
//! the same entry write the same bytes.
//!
//! Where: `$SPIKENAV_CACHE_DIR` (set and empty: no disk cache), else `$XDG_CACHE_HOME/spikenav`,
//! else `$HOME/.cache/spikenav`. Any I/O error only means the measurement is done again.

use std::fmt::Write as _;
use std::path::PathBuf;

/// First line of an entry (the format's version).
const MAGIC: &str = "spikenav bump profile v1";

/// The directory of the cache, or `None` when off.
fn dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("SPIKENAV_CACHE_DIR") {
        return (!d.is_empty()).then(|| PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d).join("spikenav"));
    }
    std::env::var_os("HOME").filter(|d| !d.is_empty()).map(|h| PathBuf::from(h).join(".cache").join("spikenav"))
}

/// The code that measures, or `None` when it is not named by a revision.
fn code_revision() -> Option<&'static str> {
    // The build script's revision, the one every run file records as `git_revision`.
    let r = env!("SPIKENAV_GIT_REVISION");
    (!r.is_empty() && r != "unknown" && !r.ends_with("-dirty")).then_some(r)
}

/// The full key: the inputs and the code.
fn key(inputs_text: &str, revision: &str) -> String {
    format!("{inputs_text}spikenav_version = {:?}\ngit_revision = {:?}\n", env!("CARGO_PKG_VERSION"), revision)
}

/// FNV-1a (64 bit), the hash of the file name and of the checksum.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

fn path(key: &str) -> Option<PathBuf> {
    Some(dir()?.join(format!("bump-{:016x}.txt", fnv1a(key))))
}

/// The entry's text for `profile` (a measured one) under `key`.
fn encode(key: &str, dt_ms: f64, per_step: &[f64]) -> String {
    let mut body = format!("{MAGIC}\n{key}---\ndt_ms {:016x}\nsteps {}\n", dt_ms.to_bits(), per_step.len());
    for p in per_step {
        let _ = writeln!(body, "{:016x}", p.to_bits());
    }
    let sum = fnv1a(&body);
    let _ = writeln!(body, "checksum {sum:016x}");
    body
}

/// The measurement of an entry's text (dt and the per-step values), if it is a whole entry for `key`.
fn decode(key: &str, text: &str) -> Option<(f64, Vec<f64>)> {
    let body_end = text.rfind("checksum ")?;
    let (body, tail) = text.split_at(body_end);
    let sum = u64::from_str_radix(tail.strip_prefix("checksum ")?.strip_suffix('\n')?, 16).ok()?;
    if sum != fnv1a(body) {
        return None;
    }
    let rest = body.strip_prefix(MAGIC)?.strip_prefix('\n')?.strip_prefix(key)?.strip_prefix("---\n")?;
    let mut lines = rest.lines();
    let bits = |s: &str| u64::from_str_radix(s, 16).ok().map(f64::from_bits);
    let dt_ms = bits(lines.next()?.strip_prefix("dt_ms ")?)?;
    let n: usize = lines.next()?.strip_prefix("steps ")?.parse().ok()?;
    let per_step = lines.map(bits).collect::<Option<Vec<f64>>>()?;
    (per_step.len() == n).then_some((dt_ms, per_step))
}

/// The stored measurement (dt, per-step values) of the inputs `inputs_text` by this binary's
/// code, if there is a valid one.
pub fn load(inputs_text: &str) -> Option<(f64, Vec<f64>)> {
    let key = key(inputs_text, code_revision()?);
    decode(&key, &std::fs::read_to_string(path(&key)?).ok()?)
}

/// Store a measurement (dt, per-step values) of the inputs `inputs_text` (best effort: errors
/// leave the cache as it was).
pub fn store(inputs_text: &str, dt_ms: f64, per_step: &[f64]) {
    let Some(rev) = code_revision() else { return };
    let key = key(inputs_text, rev);
    let Some(path) = path(&key) else { return };
    let text = encode(&key, dt_ms, per_step);
    let Some(dir) = path.parent() else { return };
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let nonce = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
    let tmp = path.with_extension(format!("{}.{nonce:09}.tmp", std::process::id()));
    if std::fs::write(&tmp, text).is_err() || std::fs::rename(&tmp, &path).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_decodes_to_the_same_bits_and_a_damaged_one_is_ignored() {
        let per_step = vec![0.0, 1.0 / 3.0, 1e-300, f64::MIN_POSITIVE, 12.5];
        let text = encode("a = 1\n", 0.1, &per_step);
        let (dt_ms, p) = decode("a = 1\n", &text).expect("a whole entry decodes");
        assert_eq!(dt_ms.to_bits(), 0.1f64.to_bits());
        assert!(p.iter().zip(&per_step).all(|(a, b)| a.to_bits() == b.to_bits()) && p.len() == per_step.len());
        // Another key, a flipped digit, a truncated file: ignored.
        assert!(decode("a = 2\n", &text).is_none());
        let flipped = text.replacen("3fd5555555555555", "3fd5555555555556", 1);
        assert_ne!(flipped, text);
        assert!(decode("a = 1\n", &flipped).is_none());
        assert!(decode("a = 1\n", &text[..text.len() / 2]).is_none());
        assert!(decode("a = 1\n", "").is_none());
    }
}
