//! Giving a complete temporary file its final name without ever replacing a file that took the
//! name after the up-front check ([`super::output::check_output`]): another process (a second
//! `spikenav run --out` to the same name without the lock, a user's `cp`) may create it while
//! this one works for minutes, and a plain rename(2) would silently destroy it.
//!
//! - Linux `renameat2(…, RENAME_NOREPLACE)`: atomic, fails with `EEXIST` when the name exists
//!   (ext4, xfs, btrfs, tmpfs, overlayfs and most local filesystems).
//! - Where the filesystem lacks it (`EINVAL`, `ENOSYS`: e.g. some network filesystems), a hard
//!   link to the final name (also atomic, also `EEXIST`), then the temporary name removed.
//! - Where it has neither (`EPERM`/`EOPNOTSUPP` for links, as FAT has), a plain rename after a
//!   last existence check: that leaves a window of microseconds instead of the whole run, and is
//!   the only case where the no-replace rule is not atomic.

use anyhow::{Context, Result};
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

/// The final name was taken by another file while this one was written: the complete file
/// keeps its temporary name.
#[derive(Debug)]
pub struct NameTaken {
    pub path: PathBuf,
    pub tmp: PathBuf,
}

impl std::fmt::Display for NameTaken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} appeared while this file was being written (another writer?) and was left as it is; the complete \
             new file keeps its temporary name {} (rename it yourself, or run again with {} to replace)",
            self.path.display(),
            self.tmp.display(),
            super::output::FORCE_HINT
        )
    }
}

impl std::error::Error for NameTaken {}

fn cstr(p: &Path) -> Result<CString> {
    CString::new(p.as_os_str().as_bytes()).with_context(|| format!("{}: a NUL byte in the name", p.display()))
}

/// Rename `tmp` to `path` unless `path` exists (module docs); [`NameTaken`] if it does.
pub fn rename_noreplace(tmp: &Path, path: &Path) -> Result<()> {
    let taken = || anyhow::Error::new(NameTaken { path: path.to_path_buf(), tmp: tmp.to_path_buf() });
    let (from, to) = (cstr(tmp)?, cstr(path)?);
    // SAFETY: both are NUL-terminated paths that outlive the call; renameat2 only reads them.
    let rc =
        unsafe { libc::renameat2(libc::AT_FDCWD, from.as_ptr(), libc::AT_FDCWD, to.as_ptr(), libc::RENAME_NOREPLACE) };
    if rc == 0 {
        return Ok(());
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EEXIST) => return Err(taken()),
        Some(libc::EINVAL) | Some(libc::ENOSYS) => {}
        _ => return Err(e).with_context(|| format!("renaming {} to {}", tmp.display(), path.display())),
    }
    match std::fs::hard_link(tmp, path) {
        Ok(()) => std::fs::remove_file(tmp)
            .with_context(|| format!("removing {} (linked to {})", tmp.display(), path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(taken()),
        Err(_) => {
            if std::fs::symlink_metadata(path).is_ok() {
                return Err(taken());
            }
            std::fs::rename(tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_existing_final_name_is_kept_and_the_new_file_keeps_its_temporary_name() {
        let dir = std::env::temp_dir().join(format!("spikenav-rename-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (tmp, path) = (dir.join("a.h5.tmp"), dir.join("a.h5"));
        std::fs::write(&tmp, "new").unwrap();
        std::fs::write(&path, "theirs").unwrap();
        let e = rename_noreplace(&tmp, &path).unwrap_err();
        assert!(e.downcast_ref::<NameTaken>().is_some(), "{e:#}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "theirs");
        assert_eq!(std::fs::read_to_string(&tmp).unwrap(), "new");
        std::fs::remove_file(&path).unwrap();
        rename_noreplace(&tmp, &path).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert!(!tmp.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
