fn main() {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`spikenav protocol … | head`) would
    // panic with a backtrace. Restore the default action: the process ends quietly when its
    // reader goes away, as `cat` or `grep` do. Files being written keep their `.tmp` names.
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid action.
    // A file-size limit (`ulimit -f`) kills a writer with SIGXFSZ, silently; ignored, the write
    // fails with EFBIG instead and the error names the file (which keeps its `.tmp` name).
    // SAFETY: as above; SIG_IGN is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    if let Err(e) = spikenav::cli::main() {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
