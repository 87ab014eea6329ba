//! The one output rule of every writer of a final name (`run --out`, `validate --out`,
//! `protocol --out`, the library's `save` calls Python's `save`/`out=` use): checked before any
//! work starts, and again when the file is saved.
//!
//! - the name must be able to become a file ([`super::lock::check_output_path`]: not ending in
//!   `/`, not a directory, not a FIFO or device);
//! - an existing final name is refused unless `force` — a run file named by mistake is never
//!   replaced silently; with `force` it is replaced only once the new file is complete;
//! - the folder it goes into (or the nearest one that exists, which the writer creates the rest
//!   below) must be a writable folder, so a read-only target fails in a millisecond, not after
//!   the work.
//!
//! Experiment output folders have their own rule (`--resume`, in `experiment::folder`): the
//! summary inside a folder a command has locked is that command's to write.

use anyhow::{bail, Result};
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

/// How a caller spells "replace it" (in an error): `--force` on the command line.
pub const FORCE_HINT: &str = "--force (force=True in Python)";

/// The final name of an output exists and `force` was not given (Python: `FileExistsError`).
#[derive(Debug)]
pub struct OutputExists {
    pub path: PathBuf,
    /// Where the name came from (`--out`, `path`).
    pub flag: String,
}

impl std::fmt::Display for OutputExists {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} exists: give another name, or add {FORCE_HINT} to replace it once the new file is complete",
            self.flag,
            self.path.display()
        )
    }
}

impl std::error::Error for OutputExists {}

/// Check the final name `path` against the output rule (module docs); `flag` names where it
/// came from (e.g. `--out`).
pub fn check_output(path: &Path, flag: &str, force: bool) -> Result<()> {
    super::lock::check_output_path(path, flag)?;
    if !force && std::fs::symlink_metadata(path).is_ok() {
        return Err(OutputExists { path: path.to_path_buf(), flag: flag.to_string() }.into());
    }
    check_writable_folder(path, flag)
}

/// The folder `path` goes into, or the nearest existing one above it, is a folder this process
/// may create files in.
fn check_writable_folder(path: &Path, flag: &str) -> Result<()> {
    let mut dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    while std::fs::symlink_metadata(dir).is_err() {
        match dir.parent() {
            Some(up) if !up.as_os_str().is_empty() => dir = up,
            _ => {
                dir = Path::new(".");
                break;
            }
        }
    }
    if !dir.is_dir() {
        bail!("{flag} {}: {} is not a folder", path.display(), dir.display());
    }
    let c = CString::new(dir.as_os_str().as_bytes())?;
    // SAFETY: `c` is a NUL-terminated path that outlives the call; access(2) only reads it.
    if unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) } != 0 {
        let e = std::io::Error::last_os_error();
        bail!("{flag} {}: cannot create files in {} ({e})", path.display(), dir.display());
    }
    Ok(())
}
