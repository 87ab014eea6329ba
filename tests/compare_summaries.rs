//! `spikenav compare-summaries A B`: `--ignore` leaves names out in both files;
//! `--ignore-where-a-lacks` only where A lacks them, so a newer revision's additions are
//! passed over against an older file and compared against a file that has them
//! (`scripts/same-runfiles.sh`).

mod common;

use common::{s, scratch, spikenav};
use std::path::Path;

/// A file with one dataset `/x`, with a `units` attribute when `units` is given.
fn file(path: &Path, units: Option<&str>) {
    let f = hdf5::File::create(path).unwrap();
    let d = f.new_dataset_builder().with_data(&[1.0f64, 2.0]).create("x").unwrap();
    if let Some(u) = units {
        let u: hdf5::types::VarLenUnicode = u.parse().unwrap();
        d.new_attr::<hdf5::types::VarLenUnicode>().create("units").unwrap().write_scalar(&u).unwrap();
    }
}

fn same(a: &Path, b: &Path, opts: &[&str]) -> bool {
    spikenav().arg("compare-summaries").args(opts).args([s(a), s(b)]).output().unwrap().status.success()
}

#[test]
fn names_left_out_only_where_a_lacks_them() {
    let dir = scratch("compare-summaries");
    let (old, new, other, ms) = (dir.join("old.h5"), dir.join("new.h5"), dir.join("other.h5"), dir.join("ms.h5"));
    file(&old, None);
    file(&new, Some("s"));
    file(&other, Some("s"));
    file(&ms, Some("ms"));
    let lacks = ["--ignore-where-a-lacks", "units"];
    assert!(!same(&old, &new, &[]), "an added attribute is a difference");
    assert!(same(&old, &new, &lacks), "A lacks `units`: left out");
    assert!(same(&new, &other, &lacks), "both have the same `units`");
    assert!(!same(&new, &ms, &lacks), "A has `units`: compared, and the values differ");
    assert!(!same(&new, &old, &lacks), "A has `units` and B lost it");
    assert!(same(&new, &ms, &["--ignore", "units"]), "--ignore leaves it out wherever it stands");
}

/// `spikenav --help` lists compare-summaries, whose `--ignore-provenance` leaves out the
/// attributes naming the build (version, revision and the attribute digests that hash them).
#[test]
fn help_lists_compare_summaries_with_an_option_to_ignore_provenance() {
    let o = common::spikenav().arg("--help").output().unwrap();
    assert!(common::stdout(&o).contains("compare-summaries"), "{}", common::stdout(&o));
    let o = common::spikenav().args(["compare-summaries", "--help"]).output().unwrap();
    assert!(common::stdout(&o).contains("--ignore-provenance"), "{}", common::stdout(&o));
}
