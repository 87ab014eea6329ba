//! The commands the docs show work: `scripts/check-docs.py` checks every `spikenav …` of
//! README.md, docs/*.md and analysis/README.md against the binary's `--help` and the
//! repository's files, and runs the cheap ones as written from a folder outside the repository.

mod common;

#[test]
fn every_documented_command_names_real_flags_and_the_cheap_ones_run() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/check-docs.py");
    let o = std::process::Command::new("python3")
        .args([script, "--bin", env!("CARGO_BIN_EXE_spikenav")])
        .output()
        .expect("python3 runs scripts/check-docs.py");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
    let ran: usize =
        out.split(" commands run").next().and_then(|s| s.trim().rsplit('\n').next()?.parse().ok()).unwrap();
    assert!(ran >= 3, "the quick start's commands are run: {out}");
}
