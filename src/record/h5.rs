//! The HDF5 writing every output file shares: scalar and string attributes, vectors, n×2
//! pairs, matrices, string lists, navigation maps, nested groups, and writing to a temporary
//! name that is renamed only when the file is complete and reads back. Run files
//! ([`super::RunFile`]), experiment summaries, validation output and the trace lab all write
//! through these.

use super::schema;
use crate::task::NavigationMap;
use anyhow::{anyhow, Context, Result};
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group, Location};
use ndarray::Array2;
use std::path::{Path, PathBuf};

/// The temporary name a file has while it is being written.
pub fn temp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Reopen a file just written and read the u32 dataset `probe` if its group is there: HDF5
/// refuses a file shorter than its superblock says (a write lost to a full disk or a file-size
/// limit), so a file that passes is whole.
pub fn verify_readable(path: &Path, probe: Option<&str>) -> Result<()> {
    let check = || -> hdf5::Result<()> {
        let f = File::open(path)?;
        if let Some(name) = probe.filter(|n| f.link_exists(split_path(n).0)) {
            f.dataset(name)?.read_raw::<u32>()?;
        }
        Ok(())
    };
    check().with_context(|| {
        format!(
            "{} does not read back after writing (disk full or a file-size limit?); it keeps its temporary name",
            path.display()
        )
    })
}

/// Check the complete temporary file `tmp` and give it its final name `path`.
pub fn commit(tmp: &Path, path: &Path, probe: Option<&str>) -> Result<()> {
    verify_readable(tmp, probe)?;
    std::fs::rename(tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Write a whole file at once: `write` fills `path.tmp`, which is closed, checked and renamed
/// to `path`; on any error the temporary file is removed and nothing is left under either
/// name. (A run file, written as the run goes, uses [`commit`] itself.)
pub fn write_file(path: &Path, write: impl FnOnce(&File) -> Result<()>) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let tmp = temp_path(path);
    let written = (|| -> Result<()> {
        let f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        write(&f)?;
        f.flush()?;
        f.close()?;
        Ok(())
    })();
    let r = written.with_context(|| format!("writing {}", tmp.display())).and_then(|()| commit(&tmp, path, None));
    if r.is_err() {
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

/// Write a scalar attribute.
pub fn write_attr<T: hdf5::H5Type>(loc: &Location, name: &str, value: T) -> Result<()> {
    loc.new_attr::<T>().shape(()).create(name)?.write_scalar(&value)?;
    Ok(())
}

/// Write a 1-D dataset.
pub fn write_vec<T: hdf5::H5Type>(g: &Group, name: &str, data: &[T]) -> Result<()> {
    g.new_dataset_builder().with_data(data).create(name).with_context(|| format!("dataset {name}"))?;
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
    g.new_dataset_builder().with_data(&arr).create(name).with_context(|| format!("dataset {name}"))?;
    Ok(())
}

/// Write an n×2 dataset from pairs.
pub fn write_pairs<T: hdf5::H5Type + Copy>(g: &Group, name: &str, data: &[[T; 2]]) -> Result<()> {
    let flat: Vec<T> = data.iter().flatten().copied().collect();
    write_matrix(g, name, data.len(), 2, &flat)
}

/// Write a 1-D dataset of strings (an empty one when `xs` is empty).
pub fn write_strings(g: &Group, name: &str, xs: &[String]) -> Result<()> {
    let v: Vec<VarLenUnicode> =
        xs.iter().map(|s| s.parse::<VarLenUnicode>().map_err(|e| anyhow!("{name}: {e:?}"))).collect::<Result<_>>()?;
    if v.is_empty() {
        g.new_dataset::<VarLenUnicode>().shape(0).create(name)?;
    } else {
        write_vec(g, name, &v)?;
    }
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

/// The `/task` attributes every file with results carries: arena, goal and step (SPEC §6).
pub fn write_task_attrs(f: &File, t: &crate::config::TaskConfig) -> Result<()> {
    let task = f.create_group(schema::TASK)?;
    for (name, v) in schema::task_attributes(t) {
        write_attr(&task, name, v)?;
    }
    Ok(())
}
