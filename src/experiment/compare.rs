//! Dataset-by-dataset comparison of two HDF5 files (summaries): same groups, datasets and
//! attributes, same shapes, same values bit for bit (NaN equals NaN). HDF5 files are not
//! byte-identical even with identical content (object headers hold times), so the
//! reproducibility tests and the SLURM check compare this way.

use crate::record::reader::open_checked;
use anyhow::Result;
use hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use hdf5::{Container, Group};
use std::path::Path;

/// The values of a dataset or attribute in a comparable form.
#[derive(Debug, PartialEq)]
enum Values {
    Int(Vec<i64>),
    Uint(Vec<u64>),
    /// Bit patterns, so that NaN compares equal to NaN.
    Float(Vec<u64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

fn values(c: &Container) -> Result<Values> {
    let t = c.dtype()?.to_descriptor()?;
    Ok(match t {
        TypeDescriptor::Integer(IntSize::U1) => Values::Int(c.read_raw::<i8>()?.into_iter().map(i64::from).collect()),
        TypeDescriptor::Integer(IntSize::U2) => Values::Int(c.read_raw::<i16>()?.into_iter().map(i64::from).collect()),
        TypeDescriptor::Integer(IntSize::U4) => Values::Int(c.read_raw::<i32>()?.into_iter().map(i64::from).collect()),
        TypeDescriptor::Integer(IntSize::U8) => Values::Int(c.read_raw::<i64>()?),
        TypeDescriptor::Unsigned(IntSize::U1) => Values::Uint(c.read_raw::<u8>()?.into_iter().map(u64::from).collect()),
        TypeDescriptor::Unsigned(IntSize::U2) => {
            Values::Uint(c.read_raw::<u16>()?.into_iter().map(u64::from).collect())
        }
        TypeDescriptor::Unsigned(IntSize::U4) => {
            Values::Uint(c.read_raw::<u32>()?.into_iter().map(u64::from).collect())
        }
        TypeDescriptor::Unsigned(IntSize::U8) => Values::Uint(c.read_raw::<u64>()?),
        TypeDescriptor::Float(FloatSize::U4) => {
            Values::Float(c.read_raw::<f32>()?.into_iter().map(|x| u64::from(x.to_bits())).collect())
        }
        TypeDescriptor::Float(FloatSize::U8) => {
            Values::Float(c.read_raw::<f64>()?.into_iter().map(f64::to_bits).collect())
        }
        TypeDescriptor::Boolean => Values::Bool(c.read_raw::<bool>()?),
        TypeDescriptor::VarLenUnicode => {
            Values::Str(c.read_raw::<VarLenUnicode>()?.into_iter().map(|s| s.as_str().to_string()).collect())
        }
        // Enums (SONATA's `sorting`) compare by their integer values.
        TypeDescriptor::Enum(e) => match e.size {
            IntSize::U1 => Values::Int(c.read_raw::<u8>()?.into_iter().map(i64::from).collect()),
            IntSize::U2 => Values::Int(c.read_raw::<u16>()?.into_iter().map(i64::from).collect()),
            IntSize::U4 => Values::Int(c.read_raw::<u32>()?.into_iter().map(i64::from).collect()),
            IntSize::U8 => Values::Uint(c.read_raw::<u64>()?),
        },
        other => anyhow::bail!("type {other:?} is not compared"),
    })
}

fn compare_container(what: &str, a: &Container, b: &Container, diffs: &mut Diffs) {
    if a.shape() != b.shape() {
        diffs.push(format!("{what}: shape {:?} vs {:?}", a.shape(), b.shape()));
        return;
    }
    match (values(a), values(b)) {
        (Ok(x), Ok(y)) if x == y => {}
        (Ok(_), Ok(_)) => diffs.push(format!("{what}: values differ")),
        (Err(e), _) | (_, Err(e)) => diffs.push(format!("{what}: {e}")),
    }
}

fn compare_attrs(path: &str, a: &hdf5::Location, b: &hdf5::Location, diffs: &mut Diffs) -> Result<()> {
    let (mut na, mut nb) = diffs.kept(a.attr_names()?, b.attr_names()?);
    na.sort();
    nb.sort();
    if na != nb {
        diffs.push(format!("{path}: attributes {na:?} vs {nb:?}"));
        return Ok(());
    }
    for n in &na {
        let (x, y) = (a.attr(n)?, b.attr(n)?);
        compare_container(&format!("{path}@{n}"), &x, &y, diffs);
    }
    Ok(())
}

fn compare_group(path: &str, a: &Group, b: &Group, diffs: &mut Diffs) -> Result<()> {
    compare_attrs(path, a, b, diffs)?;
    let (mut ma, mut mb) = diffs.kept(a.member_names()?, b.member_names()?);
    ma.sort();
    mb.sort();
    if ma != mb {
        diffs.push(format!("{path}: members {ma:?} vs {mb:?}"));
        return Ok(());
    }
    for m in &ma {
        let p = format!("{}/{m}", path.trim_end_matches('/'));
        match (a.group(m), b.group(m)) {
            (Ok(ga), Ok(gb)) => compare_group(&p, &ga, &gb, diffs)?,
            _ => {
                let (da, db) = (a.dataset(m)?, b.dataset(m)?);
                compare_attrs(&p, &da, &db, diffs)?;
                compare_container(&p, &da, &db, diffs);
            }
        }
    }
    Ok(())
}

/// The differences found so far, and the attribute and member names left out of the comparison.
struct Diffs<'a> {
    found: Vec<String>,
    ignore: &'a Ignore<'a>,
}

impl Diffs<'_> {
    fn push(&mut self, d: String) {
        self.found.push(d);
    }
    /// The names of one place in A and in B that are compared: all but those of
    /// [`Ignore::always`], and those of [`Ignore::where_a_lacks`] that A has.
    fn kept(&self, a: Vec<String>, b: Vec<String>) -> (Vec<String>, Vec<String>) {
        let left_out = |n: &String| {
            self.ignore.always.contains(&n.as_str())
                || (self.ignore.where_a_lacks.contains(&n.as_str()) && !a.contains(n))
        };
        let b = b.into_iter().filter(|n| !left_out(n)).collect();
        let a = a.iter().filter(|n| !left_out(n)).cloned().collect();
        (a, b)
    }
}

/// Names (of attributes, groups, datasets) a comparison leaves out.
#[derive(Debug, Clone, Copy, Default)]
pub struct Ignore<'a> {
    /// Left out wherever they stand, in either file.
    pub always: &'a [&'a str],
    /// Left out at a place where the first file lacks them: what a newer revision (the second
    /// file) adds is passed over against an older one that did not write it yet, and compared
    /// against one that does (`scripts/same-runfiles.sh`).
    pub where_a_lacks: &'a [&'a str],
}

/// The differences between two HDF5 files (empty when they hold the same data).
pub fn compare_files(a: &Path, b: &Path) -> Result<Vec<String>> {
    compare_files_except(a, b, &Ignore::default())
}

/// [`compare_files`] leaving out the names of `ignore`.
pub fn compare_files_except(a: &Path, b: &Path, ignore: &Ignore) -> Result<Vec<String>> {
    let (fa, fb) = (open_checked(a)?, open_checked(b)?);
    let mut diffs = Diffs { found: Vec::new(), ignore };
    compare_group("/", &fa, &fb, &mut diffs)?;
    Ok(diffs.found)
}
