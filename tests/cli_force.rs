//! `spikenav run` keeps an existing `--out`: refused without `--force` (the file untouched),
//! replaced with it, by a complete run file.

mod common;

use common::{s, scratch, spikenav};

#[test]
fn run_refuses_an_existing_out_unless_forced() {
    let dir = scratch("cli-force");
    let out = dir.join("run.h5");
    std::fs::write(&out, b"previous results").unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml");
    let args = ["run", model, "--trials", "2", "--out", s(&out)];
    let refused = spikenav().args(args).output().unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("exists") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"previous results", "the existing file is untouched");

    let forced = spikenav().args(args).arg("--force").output().unwrap();
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    let f = hdf5::File::open(&out).expect("replaced by a run file");
    assert_eq!(f.dataset("trials/latency").unwrap().size(), 2);
}
