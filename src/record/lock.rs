//! One writer per final name, by construction. Every output file (run file, summary, protocol
//! and validation output) is written as `NAME.tmp` and renamed to `NAME`; before anything is
//! created the writer takes [`WriteLock`] on `NAME.lock` (an exclusive `flock`, the holder's
//! pid inside) and keeps it until the rename. Only the holder may touch `NAME.tmp`: it removes
//! one left by a killed writer and creates its own exclusively (`O_EXCL`), so no process ever
//! truncates a file another one is writing. A second writer of the same name fails at once,
//! naming the process that holds it.
//!
//! The kernel releases a `flock` when its process ends however it ends, so a killed writer
//! leaves no stale lock (at most a lock file, which the next writer takes over). A finishing
//! writer removes the lock file while it still holds it; a waiter that locked the removed file
//! notices that the name now points elsewhere and tries again.

use anyhow::{bail, Context, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::Write;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// The lock file of the final name `path`.
pub fn lock_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".lock");
    PathBuf::from(s)
}

/// Refuse an output name that cannot become a file, before any work is done: one ending in
/// `/` (it would build a hidden `.tmp` inside a folder), an existing directory, or an
/// existing name that is not a regular file (a FIFO, a device). `flag` names where the path
/// came from (e.g. `--out`).
pub fn check_output_path(path: &Path, flag: &str) -> Result<()> {
    let text = path.to_string_lossy();
    if text.is_empty() || text.ends_with('/') || path.file_name().is_none() {
        bail!("{flag} {text}: expected a file name (it ends in `/` or names no file), e.g. {flag} results/run.h5");
    }
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => bail!("{flag} {text} is an existing directory: give a file name inside it"),
        Ok(m) if !m.is_file() => bail!("{flag} {text} exists and is not a regular file: give another name"),
        _ => Ok(()),
    }
}

/// The exclusive right to write the final name `path` (module docs). Dropping it removes the
/// lock file and releases the lock.
#[derive(Debug)]
pub struct WriteLock {
    file: File,
    lock: PathBuf,
}

/// How often [`WriteLock::acquire`] retries when the lock file it locked was removed by a
/// finishing writer in the meantime (each retry means another writer finished: never a wait).
const RETRIES: usize = 100;

impl WriteLock {
    /// Take the lock of `path` or fail at once naming the process that holds it.
    pub fn acquire(path: &Path) -> Result<Self> {
        check_output_path(path, "output file")?;
        let lock = lock_path(path);
        for _ in 0..RETRIES {
            let mut file = open_lock_file(&lock)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let holder = std::fs::read_to_string(&lock).unwrap_or_default();
                    let holder = match holder.trim() {
                        "" => "another process".to_string(),
                        pid => format!("process {pid}"),
                    };
                    bail!(
                        "{} is being written by {holder} (it holds {}): one writer per file; wait for it to \
                         finish or choose another output name",
                        path.display(),
                        lock.display()
                    );
                }
                Err(TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("locking {}", lock.display()));
                }
            }
            let inode = |m: std::fs::Metadata| (m.dev(), m.ino());
            let ours = file.metadata().map(inode).ok();
            if ours.is_none() || std::fs::metadata(&lock).map(inode).ok() != ours {
                continue; // the file we locked was removed by a writer that finished: retry
            }
            file.set_len(0)
                .and_then(|()| write!(file, "{}", std::process::id()).and_then(|()| file.flush()))
                .with_context(|| format!("writing the lock file {}", lock.display()))?;
            return Ok(Self { file, lock });
        }
        bail!("{}: could not take the lock {} (it keeps changing hands)", path.display(), lock.display())
    }
}

impl Drop for WriteLock {
    fn drop(&mut self) {
        // Removed while still held (module docs); the lock goes with the file handle.
        let _ = std::fs::remove_file(&self.lock);
        let _ = self.file.unlock();
    }
}

/// Open (creating it if missing) the lock file `path` without following a symlink
/// (`O_NOFOLLOW`), and refuse it unless it is a regular file with one link: a lock file that
/// someone aimed elsewhere (a symlink, a hard link to another file, a FIFO) would have its
/// target truncated and overwritten with our pid. Every lock of spikenav is opened here.
pub fn open_lock_file(path: &Path) -> Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC)
        .open(path)
        .map_err(|e| match e.raw_os_error() {
            Some(libc::ELOOP) => anyhow::anyhow!(
                "the lock file {} is a symbolic link: refused (a lock is always a regular file of its own; remove \
                 the link)",
                path.display()
            ),
            _ => anyhow::Error::new(e).context(format!("creating the lock file {}", path.display())),
        })?;
    let meta = file.metadata().with_context(|| format!("reading the lock file {}", path.display()))?;
    if !meta.is_file() || meta.nlink() != 1 {
        bail!(
            "the lock file {} is not a regular file with one link ({}): refused (a lock is always a regular file \
             of its own; remove it)",
            path.display(),
            if meta.is_file() { format!("{} links", meta.nlink()) } else { "not a regular file".to_string() }
        );
    }
    Ok(file)
}

/// Create the temporary file `tmp` of a name whose [`WriteLock`] the caller holds: a left-over
/// `tmp` is a killed writer's (a live one would hold the lock) and is removed first (a symlink
/// is removed as a link, its target untouched); then the file is created exclusively
/// ([`create_new_h5`]), so nothing another process may hold is ever truncated.
pub fn create_temp_h5(tmp: &Path, _lock: &WriteLock) -> Result<hdf5::File> {
    match std::fs::remove_file(tmp) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("removing the left-over {}", tmp.display())),
    }
    create_new_h5(tmp)
}

/// Create the HDF5 file `path` exclusively (`O_CREAT | O_EXCL`): refused when the name exists
/// in any form, a file or a symlink (which `O_EXCL` never follows), so the second defence
/// behind the write lock holds even against a name created after the left-over was removed.
pub fn create_new_h5(path: &Path) -> Result<hdf5::File> {
    hdf5::File::create_excl(path).with_context(|| format!("creating {} (it must not exist)", path.display()))
}
