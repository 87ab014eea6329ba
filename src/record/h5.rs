//! The HDF5 writing every output file shares: scalar and string attributes, vectors, n×2
//! pairs, matrices, string lists, navigation maps, nested groups, every dataset checksummed
//! ([`checked`]), and writing to a temporary name that is renamed only when the file is
//! complete and every dataset reads back. Run files
//! ([`super::RunFile`]), experiment summaries, validation output and the trace lab all write
//! through these.

use super::schema;
use crate::task::NavigationMap;
use anyhow::{anyhow, Context, Result};
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group, Location, LocationType};
use ndarray::Array2;
use std::path::{Path, PathBuf};

/// The temporary name a file has while it is being written.
pub fn temp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Reopen a file just written and read every dataset back: HDF5 refuses a file shorter than
/// its superblock says (a write lost to a full disk or a file-size limit) and a chunk whose
/// fletcher32 checksum does not match, so a file that passes is whole.
pub fn verify_readable(path: &Path) -> Result<()> {
    let f = File::open(path).with_context(|| {
        format!(
            "{} does not read back after writing (disk full or a file-size limit?); it keeps its temporary name",
            path.display()
        )
    })?;
    verify_datasets(&f)
        .with_context(|| format!("{} does not read back after writing; it keeps its temporary name", path.display()))
}

/// Read every dataset of `f` (checking its checksum, [`checked`], or the content hash of a
/// string dataset, [`write_strings`]); an error naming the first
/// dataset that does not read back.
pub fn verify_datasets(f: &File) -> Result<()> {
    fn walk(g: &Group) -> Result<()> {
        for d in g.datasets()? {
            read_through(&d).with_context(|| {
                format!("dataset {} is damaged (it fails its checksum or does not read back)", d.name())
            })?;
        }
        for sub in g.groups()? {
            walk(&sub)?;
        }
        Ok(())
    }
    walk(f)?;
    verify_attribute_digests(f)
}

/// Root attribute of every file spikenav writes: one line `PATH@NAME HASH` per other attribute
/// of the file (the root's, every group's and dataset's), HASH the FNV-1a (64 bit) of its
/// type, shape and value. HDF5 checksums no attribute, so an edited `/task@goal_x_cm`,
/// `/@model` or `/@confidence` would read back as if written so; with these lines every reader
/// ([`verify_datasets`]) names the attribute that no longer matches. A file without the
/// attribute (written before it existed) reads as before.
pub const ATTRIBUTE_DIGESTS: &str = "attribute_digests";

/// FNV-1a (64 bit) of `bytes`, continuing from `h`.
fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h = (*h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// FNV-1a (64 bit) of `text`, as 16 hex digits: the digest of a stored text (an experiment's
/// `experiment.toml`).
pub fn text_digest(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    fnv(&mut h, text.as_bytes());
    format!("{h:016x}")
}

/// The hash of an attribute's type, shape and value.
fn attribute_hash(a: &hdf5::Attribute) -> Result<u64> {
    use hdf5::types::{FloatSize, IntSize, TypeDescriptor as T};
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let desc = a.dtype()?.to_descriptor()?;
    fnv(&mut h, format!("{desc:?} {:?}", a.shape()).as_bytes());
    macro_rules! num {
        ($t:ty) => {
            for x in a.read_raw::<$t>()? {
                fnv(&mut h, &x.to_le_bytes());
            }
        };
    }
    match desc {
        T::Float(FloatSize::U8) => num!(f64),
        T::Float(FloatSize::U4) => num!(f32),
        T::Unsigned(IntSize::U1) => num!(u8),
        T::Unsigned(IntSize::U2) => num!(u16),
        T::Unsigned(IntSize::U4) => num!(u32),
        T::Unsigned(IntSize::U8) => num!(u64),
        T::Integer(IntSize::U1) => num!(i8),
        T::Integer(IntSize::U2) => num!(i16),
        T::Integer(IntSize::U4) => num!(i32),
        T::Integer(IntSize::U8) => num!(i64),
        T::Boolean => {
            for x in a.read_raw::<bool>()? {
                fnv(&mut h, &[x as u8]);
            }
        }
        T::VarLenUnicode => {
            for x in a.read_raw::<VarLenUnicode>()? {
                fnv(&mut h, x.as_str().as_bytes());
                fnv(&mut h, &[0]);
            }
        }
        T::Enum(_) => {
            for x in a.read_raw::<schema::Sorting>()? {
                fnv(&mut h, &[x as u8]);
            }
        }
        other => anyhow::bail!("type {other:?} is not one spikenav writes"),
    }
    Ok(h)
}

/// (`PATH@NAME`, hash) of every attribute of `f` but [`ATTRIBUTE_DIGESTS`], sorted.
fn attribute_hashes(f: &File) -> Result<Vec<(String, u64)>> {
    fn of(loc: &Location, path: &str, out: &mut Vec<(String, u64)>) -> Result<()> {
        for name in loc.attr_names()? {
            if path == "/" && name == ATTRIBUTE_DIGESTS {
                continue;
            }
            let at = if path == "/" { format!("/@{name}") } else { format!("{path}@{name}") };
            let h = attribute_hash(&loc.attr(&name)?).with_context(|| format!("attribute {at}"))?;
            out.push((at, h));
        }
        Ok(())
    }
    // Paths are built from the link names on the way down, not asked of HDF5: `Location::name`
    // of an object `Group::datasets`/`groups` opened (by token) makes HDF5 search the file for
    // it, which was 40 % of writing a run file (callgrind, issue 31). The same paths, since
    // run files link every object once (hard links only).
    fn walk(g: &Group, path: &str, out: &mut Vec<(String, u64)>) -> Result<()> {
        of(g, path, out)?;
        let child = |name: &str| if path == "/" { format!("/{name}") } else { format!("{path}/{name}") };
        let mut subgroups = Vec::new();
        for name in g.member_names()? {
            let kind = g.loc_type_by_name(&name)?;
            if kind == LocationType::Dataset {
                let d = g.dataset(&name)?;
                of(&d, &child(&name), out)?;
            } else if kind == LocationType::Group {
                subgroups.push(name);
            }
        }
        for name in subgroups {
            walk(&g.group(&name)?, &child(&name), out)?;
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(f, "/", &mut out)?;
    out.sort();
    Ok(out)
}

/// Store [`ATTRIBUTE_DIGESTS`] in `f`: the last attribute a writer writes, after every other.
pub fn write_attribute_digests(f: &File) -> Result<()> {
    let lines: Vec<String> = attribute_hashes(f)?.iter().map(|(at, h)| format!("{at} {h:016x}")).collect();
    write_str_list_attr(f, ATTRIBUTE_DIGESTS, &lines.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Check every attribute of `f` against its [`ATTRIBUTE_DIGESTS`] line (when the file has
/// them): an error naming the first attribute edited, added or removed since writing.
pub fn verify_attribute_digests(f: &File) -> Result<()> {
    if !f.attr_names()?.iter().any(|n| n == ATTRIBUTE_DIGESTS) {
        return Ok(());
    }
    let lines: Vec<VarLenUnicode> = f.attr(ATTRIBUTE_DIGESTS)?.read_raw()?;
    let stored: std::collections::BTreeMap<&str, &str> =
        lines.iter().filter_map(|l| l.as_str().rsplit_once(' ')).collect();
    let now = attribute_hashes(f)?;
    for (at, h) in &now {
        match stored.get(at.as_str()) {
            Some(s) if *s == format!("{h:016x}") => {}
            Some(_) => {
                anyhow::bail!("attribute {at} does not match its digest in /@{ATTRIBUTE_DIGESTS}: edited after writing")
            }
            None => anyhow::bail!("attribute {at} has no digest in /@{ATTRIBUTE_DIGESTS}: added after writing"),
        }
    }
    if let Some(gone) = stored.keys().find(|k| !now.iter().any(|(at, _)| at == *k)) {
        anyhow::bail!("attribute {gone} is listed in /@{ATTRIBUTE_DIGESTS} but missing: removed after writing");
    }
    Ok(())
}

/// Read all of `d` (in slices, so a large spike dataset needs no more memory than one slice).
fn read_through(d: &hdf5::Dataset) -> Result<()> {
    use hdf5::types::{FloatSize, IntSize, TypeDescriptor as T};
    fn all<X: hdf5::H5Type>(d: &hdf5::Dataset) -> Result<()> {
        /// Elements read at once.
        const SLICE: usize = 1 << 20;
        let shape = d.shape();
        if shape.len() == 1 {
            for a in (0..shape[0]).step_by(SLICE) {
                d.read_slice_1d::<X, _>(a..(a + SLICE).min(shape[0]))?;
            }
        } else {
            d.read_raw::<X>()?;
        }
        Ok(())
    }
    match d.dtype()?.to_descriptor()? {
        T::Float(FloatSize::U8) => all::<f64>(d),
        T::Float(FloatSize::U4) => all::<f32>(d),
        T::Unsigned(IntSize::U1) => all::<u8>(d),
        T::Unsigned(IntSize::U2) => all::<u16>(d),
        T::Unsigned(IntSize::U4) => all::<u32>(d),
        T::Unsigned(IntSize::U8) => all::<u64>(d),
        T::Integer(IntSize::U1) => all::<i8>(d),
        T::Integer(IntSize::U2) => all::<i16>(d),
        T::Integer(IntSize::U4) => all::<i32>(d),
        T::Integer(IntSize::U8) => all::<i64>(d),
        T::Boolean => all::<bool>(d),
        T::VarLenUnicode => check_strings(d),
        other => Err(anyhow!("type {other:?} is not one spikenav writes")),
    }
}

/// Check the complete temporary file `tmp` and give it its final name `path` (its
/// [`WriteLock`](super::lock::WriteLock) held by the caller). Unless `replace` (`--force`, or a
/// file the caller owns such as the summary of a folder it has locked) the rename never
/// replaces a file that took the final name after the up-front check
/// ([`super::output::check_output`]): it fails with [`NameTaken`] and `tmp` keeps the work.
pub fn commit(tmp: &Path, path: &Path, replace: bool) -> Result<()> {
    verify_readable(tmp)?;
    if replace {
        return std::fs::rename(tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()));
    }
    super::rename::rename_noreplace(tmp, path)
}

pub use super::rename::NameTaken;

/// Write a whole file at once: `write` fills `path.tmp`, which is closed, checked and renamed
/// to `path` ([`commit`]; replacing an existing `path` only when `replace`), all under `path`'s
/// [`WriteLock`](super::lock::WriteLock); on any error but [`NameTaken`] the temporary file is
/// removed and nothing is left under either name. (A run file, written as
/// the run goes, uses [`commit`] itself.)
pub fn write_file(path: &Path, replace: bool, write: impl FnOnce(&File) -> Result<()>) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let lock = super::lock::WriteLock::acquire(path)?;
    let tmp = temp_path(path);
    let written = (|| -> Result<()> {
        let f = super::lock::create_temp_h5(&tmp, &lock)?;
        write(&f)?;
        write_attribute_digests(&f)?;
        f.flush()?;
        f.close()?;
        Ok(())
    })();
    let r = written.with_context(|| format!("writing {}", tmp.display())).and_then(|()| commit(&tmp, path, replace));
    // A complete file whose final name was taken meanwhile keeps its temporary name (the
    // error says so); anything else is removed.
    if r.as_ref().is_err_and(|e| e.downcast_ref::<NameTaken>().is_none()) {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// Write a string attribute.
pub fn write_str_attr(loc: &Location, name: &str, value: &str) -> Result<()> {
    let v: VarLenUnicode = value.parse().map_err(|e| anyhow!("attribute {name}: {e:?}"))?;
    loc.new_attr::<VarLenUnicode>().shape(()).create(name)?.write_scalar(&v)?;
    Ok(())
}

/// Read a string attribute.
pub fn read_str_attr(loc: &Location, name: &str) -> Result<String> {
    Ok(loc.attr(name)?.read_scalar::<VarLenUnicode>()?.as_str().to_string())
}

/// Write a 1-D string attribute (such as a dataset's axis labels).
pub fn write_str_list_attr(loc: &Location, name: &str, values: &[&str]) -> Result<()> {
    let v: Vec<VarLenUnicode> =
        values.iter().map(|s| s.parse().map_err(|e| anyhow!("attribute {name}: {e:?}"))).collect::<Result<_>>()?;
    loc.new_attr_builder().with_data(&v).create(name)?;
    Ok(())
}

/// The root attributes saying which code wrote a file: the crate version and the source
/// revision captured at build time (`build.rs`; `-dirty` when the sources differed from it).
pub fn write_provenance(f: &File) -> Result<()> {
    write_str_attr(f, schema::root::SPIKENAV_VERSION, env!("CARGO_PKG_VERSION"))?;
    write_str_attr(f, schema::attr::GIT_REVISION, GIT_REVISION)
}

/// The source revision this binary was built from (see `build.rs`).
pub const GIT_REVISION: &str = env!("SPIKENAV_GIT_REVISION");

/// Label every dataset of `f` with the `units`, `description` and `dimensions` of its entry in
/// [`schema::DATASETS`]; an error names a dataset the schema does not describe (so the
/// schema, and the file-layout table generated from it, cannot fall behind the writer).
pub fn describe_datasets(f: &File) -> Result<()> {
    fn walk(g: &Group) -> Result<()> {
        for d in g.datasets()? {
            let name = d.name();
            let doc = schema::dataset_doc(&name)
                .ok_or_else(|| anyhow!("dataset {name} has no entry in record::schema::DATASETS"))?;
            anyhow::ensure!(
                doc.dimensions.len() == d.ndim(),
                "dataset {name} has {} axes, its schema entry labels {}",
                d.ndim(),
                doc.dimensions.len()
            );
            write_str_attr(&d, schema::attr::UNITS, doc.units)?;
            write_str_attr(&d, schema::attr::DESCRIPTION, doc.description)?;
            write_str_list_attr(&d, schema::attr::DIMENSIONS, doc.dimensions)?;
        }
        for sub in g.groups()? {
            walk(&sub)?;
        }
        Ok(())
    }
    walk(f)
}

/// Write a scalar attribute.
pub fn write_attr<T: hdf5::H5Type>(loc: &Location, name: &str, value: T) -> Result<()> {
    loc.new_attr::<T>().shape(()).create(name)?.write_scalar(&value)?;
    Ok(())
}

/// A dataset builder with HDF5's fletcher32 checksum on every chunk (chunked layout, chosen
/// by hdf5-rust): every reader of the file (HDF5 checks it on each read, h5py too) then
/// detects a damaged chunk instead of returning its bytes. Every dataset spikenav writes is
/// built here but the string datasets ([`write_strings`]).
pub fn checked(g: &Group) -> hdf5::DatasetBuilder {
    g.new_dataset_builder().fletcher32()
}

/// Datasets of at least this many elements are compressed ([`compressed`]); smaller ones would
/// gain nothing from it but a filter to read through.
pub const COMPRESS_FROM: usize = 4096;

/// gzip level of the large datasets: 4 of 9, nearly the size of level 9 at a fraction of its
/// time (the spike times of a raster run dominate a run file).
pub const GZIP_LEVEL: u8 = 4;

/// [`checked`], with the byte shuffle and gzip ahead of the checksum (the order h5py uses):
/// the shuffle groups the bytes of equal rank of neighbouring values (sign and exponent of the
/// spike times, the high bytes of node ids), which gzip then compresses well. Lossless: the
/// values read back bit for bit. Readers need nothing but HDF5's built-in filters.
pub fn compressed(g: &Group) -> hdf5::DatasetBuilder {
    g.new_dataset_builder().shuffle().deflate(GZIP_LEVEL).fletcher32()
}

/// [`compressed`] from [`COMPRESS_FROM`] elements on, [`checked`] below.
fn builder_for(g: &Group, elements: usize) -> hdf5::DatasetBuilder {
    if elements >= COMPRESS_FROM {
        compressed(g)
    } else {
        checked(g)
    }
}

/// Write a 1-D dataset.
pub fn write_vec<T: hdf5::H5Type>(g: &Group, name: &str, data: &[T]) -> Result<()> {
    builder_for(g, data.len()).with_data(data).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Write a dense row-major `rows × cols` dataset.
pub fn write_matrix<T: hdf5::H5Type + Clone>(
    g: &Group,
    name: &str,
    rows: usize,
    cols: usize,
    data: &[T],
) -> Result<()> {
    let arr = Array2::from_shape_vec((rows, cols), data.to_vec()).with_context(|| format!("dataset {name}"))?;
    builder_for(g, data.len()).with_data(&arr).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Write a dense row-major `rows × cols` matrix of learned doubles (the PC→AC weights) without
/// compression, with the checksum: their mantissas are the learning's own noise, which gzip
/// cannot shrink (72 × 400 weights after 30 trials: 230 → 202 kB, 12 %), while compressing
/// them was most of the time a short run spent writing its file.
pub fn write_matrix_raw(g: &Group, name: &str, rows: usize, cols: usize, data: &[f64]) -> Result<()> {
    let arr = Array2::from_shape_vec((rows, cols), data.to_vec()).with_context(|| format!("dataset {name}"))?;
    checked(g).with_data(&arr).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Write an n×2 dataset from pairs.
pub fn write_pairs<T: hdf5::H5Type + Copy>(g: &Group, name: &str, data: &[[T; 2]]) -> Result<()> {
    let flat: Vec<T> = data.iter().flatten().copied().collect();
    write_matrix(g, name, data.len(), 2, &flat)
}

/// Attribute of a string dataset holding [`content_hash`] of its strings: HDF5 cannot filter
/// variable-length data, so string datasets carry this instead of fletcher32.
pub const CONTENT_HASH: &str = "content_hash_fnv1a64";

/// FNV-1a (64 bit) of the strings, each followed by a NUL byte.
pub fn content_hash<S: AsRef<str>>(xs: &[S]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in xs.iter().flat_map(|s| s.as_ref().bytes().chain([0])) {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Write a 1-D dataset of strings (an empty one when `xs` is empty) with its
/// [`CONTENT_HASH`] attribute.
pub fn write_strings(g: &Group, name: &str, xs: &[String]) -> Result<()> {
    let v: Vec<VarLenUnicode> =
        xs.iter().map(|s| s.parse::<VarLenUnicode>().map_err(|e| anyhow!("{name}: {e:?}"))).collect::<Result<_>>()?;
    let d = if v.is_empty() {
        g.new_dataset::<VarLenUnicode>().shape(0).create(name)?
    } else {
        g.new_dataset_builder().with_data(&v).create(name).with_context(|| format!("dataset {name}"))?
    };
    d.new_attr::<u64>().shape(()).create(CONTENT_HASH)?.write_scalar(&content_hash(xs))?;
    Ok(())
}

/// Read a string dataset and check its [`CONTENT_HASH`].
fn check_strings(d: &hdf5::Dataset) -> Result<()> {
    let v: Vec<VarLenUnicode> = d.read_raw()?;
    let stored: u64 = d.attr(CONTENT_HASH).with_context(|| format!("no attribute {CONTENT_HASH}"))?.read_scalar()?;
    let strs: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    anyhow::ensure!(content_hash(&strs) == stored, "its strings do not match their {CONTENT_HASH}");
    Ok(())
}

/// Open `path` (`a/b/c`) as a group, creating the missing parts.
pub fn ensure_group(file: &File, path: &str) -> Result<Group> {
    let mut g: Group = file.as_group()?;
    for part in path.split('/').filter(|s| !s.is_empty()) {
        g = match g.group(part) {
            Ok(x) => x,
            Err(_) => g.create_group(part)?,
        };
    }
    Ok(g)
}

/// Whether the object `a/b/c` exists (every group on the way too).
pub fn has_path(f: &File, path: &str) -> bool {
    let mut at = String::new();
    path.split('/').filter(|s| !s.is_empty()).all(|part| {
        if !at.is_empty() {
            at.push('/');
        }
        at.push_str(part);
        f.link_exists(&at)
    })
}

/// Split `a/b/c` into (`a/b`, `c`).
pub fn split_path(path: &str) -> (&str, &str) {
    match path.trim_matches('/').rsplit_once('/') {
        Some((g, n)) => (g, n),
        None => ("", path.trim_matches('/')),
    }
}

/// Write a navigation map as the group `group` (its datasets named by [`schema::map`]).
pub fn write_map(f: &File, group: &str, m: &NavigationMap) -> Result<()> {
    let g = ensure_group(f, group)?;
    write_vec(&g, schema::map::X_CM, &m.x_cm)?;
    write_vec(&g, schema::map::Y_CM, &m.y_cm)?;
    write_vec(&g, schema::map::ANGLE_RAD, &m.angle_rad)?;
    Ok(())
}

/// Read the navigation map stored as the group `group`.
pub fn read_map(f: &File, group: &str) -> Result<NavigationMap> {
    let g = f.group(group).with_context(|| format!("group {group}"))?;
    Ok(NavigationMap {
        x_cm: g.dataset(schema::map::X_CM)?.read_raw()?,
        y_cm: g.dataset(schema::map::Y_CM)?.read_raw()?,
        angle_rad: g.dataset(schema::map::ANGLE_RAD)?.read_raw()?,
    })
}

/// The `/task` attributes every file with results carries: arena, goal and step (docs/model.md §6).
pub fn write_task_attrs(f: &File, t: &crate::config::TaskConfig) -> Result<()> {
    let task = f.create_group(schema::TASK)?;
    for (name, v) in schema::task_attributes(t) {
        write_attr(&task, name, v)?;
    }
    Ok(())
}
