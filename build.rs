//! Captures the source revision at build time, so that every output file can say which code
//! wrote it without running `git` at run time (an installed binary has no repository).
//!
//! `SPIKENAV_GIT_REVISION` is set for the crate to the commit hash, with `-dirty` when the
//! sources (`src/`, `build.rs`, `Cargo.toml`, `Cargo.lock`) differ from that commit; when the
//! environment variable `SPIKENAV_GIT_REVISION` is set at build time it is taken as it is (a
//! build from a tarball), and without git or a repository the revision is `unknown`.

use std::path::PathBuf;
use std::process::Command;

/// The sources whose changes make a build `-dirty`; the build script reruns when they change.
const SOURCES: [&str; 4] = ["src", "build.rs", "Cargo.toml", "Cargo.lock"];

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=SPIKENAV_GIT_REVISION");
    for s in SOURCES {
        println!("cargo:rerun-if-changed={s}");
    }
    let revision = match std::env::var("SPIKENAV_GIT_REVISION") {
        Ok(r) if !r.is_empty() => r,
        _ => revision_from_git().unwrap_or_else(|| "unknown".to_string()),
    };
    println!("cargo:rustc-env=SPIKENAV_GIT_REVISION={revision}");
}

fn revision_from_git() -> Option<String> {
    // A commit or a checkout moves HEAD and appends to its reflog: rebuild then too.
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        for f in ["HEAD", "logs/HEAD"] {
            let p = PathBuf::from(&dir).join(f);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
    }
    let hash = git(&["rev-parse", "HEAD"])?;
    let mut diff = vec!["diff", "--quiet", "HEAD", "--"];
    diff.extend(SOURCES);
    let clean = Command::new("git").args(&diff).status().ok()?.success();
    Some(if clean { hash } else { format!("{hash}-dirty") })
}
