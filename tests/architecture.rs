//! The arrows of the code run one way (ARCHITECTURE): no two source files import each other.
//! A small check over the `use` lines of `src/`: each `use crate::…`, `use super::…` or
//! `use self::…` path is resolved to the file of the longest module prefix it names, and a
//! pair of files that import each other is a circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `src/` with its module path (`crate::task::record`, `crate::task`
/// for `task/mod.rs`, `crate` for `lib.rs`).
fn modules(src: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(src, &mut files);
    files
        .into_iter()
        .filter(|p| p.file_name().unwrap() != "main.rs")
        .map(|p| {
            let rel = p.strip_prefix(src).unwrap().with_extension("");
            let mut m: Vec<String> = vec!["crate".into()];
            m.extend(rel.iter().map(|c| c.to_string_lossy().into_owned()));
            if m.last().is_some_and(|l| l == "mod" || l == "lib") {
                m.pop();
            }
            (m, p)
        })
        .collect()
}

/// The `use` statements of a file (joined across lines), without `pub`, `use` and `;`.
fn use_statements(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("#[cfg(test)]") {
            break; // test modules may import what they test
        }
        match &mut cur {
            Some(c) => c.push_str(t),
            None => {
                let rest = t.strip_prefix("pub(crate) ").or_else(|| t.strip_prefix("pub ")).unwrap_or(t);
                if let Some(r) = rest.strip_prefix("use ") {
                    cur = Some(r.to_string());
                }
            }
        }
        if cur.as_ref().is_some_and(|c| c.contains(';')) {
            let c = cur.take().unwrap();
            out.push(c.split(';').next().unwrap().replace(' ', ""));
        }
    }
    out
}

/// Expand one brace level: `a::{b::C, d}` → [`a::b::C`, `a::d`] (deeper groups keep their prefix).
fn expand(stmt: &str) -> Vec<String> {
    match stmt.find('{') {
        None => vec![stmt.to_string()],
        Some(i) => {
            let prefix = &stmt[..i];
            let inner = stmt[i + 1..].trim_end_matches('}');
            let mut items = Vec::new();
            let (mut depth, mut start) = (0, 0);
            for (k, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        items.push(&inner[start..k]);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            items.push(&inner[start..]);
            items
                .into_iter()
                .filter(|x| !x.is_empty())
                .map(|x| format!("{prefix}{}", x.split('{').next().unwrap()))
                .collect()
        }
    }
}

/// The module a path names, relative to the importing module `here` (a file's module path; for
/// `mod.rs`/`lib.rs` the module itself, for `x.rs` the module `x`).
fn resolve(path: &str, here: &[String]) -> Option<Vec<String>> {
    let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
    let mut base: Vec<String>;
    let mut rest = &segs[..];
    match segs.first()? {
        &"crate" => {
            base = vec!["crate".into()];
            rest = &segs[1..];
        }
        &"super" | &"self" => {
            base = here.to_vec();
            while let Some(&s) = rest.first() {
                match s {
                    "super" => {
                        base.pop();
                    }
                    "self" => {}
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
        _ => return None, // another crate, or a name in scope
    }
    base.extend(rest.iter().map(|s| s.to_string()));
    Some(base)
}

#[test]
fn no_two_source_files_import_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mods = modules(&src);
    let mut edges: BTreeSet<(PathBuf, PathBuf)> = BTreeSet::new();
    for (here, file) in &mods {
        let text = std::fs::read_to_string(file).unwrap();
        for stmt in use_statements(&text) {
            for p in expand(&stmt) {
                let Some(mut target) = resolve(&p, here) else { continue };
                // The longest prefix that is a file of ours.
                while !target.is_empty() && !mods.contains_key(&target) {
                    target.pop();
                }
                if let Some(to) = mods.get(&target) {
                    if to != file {
                        edges.insert((file.clone(), to.clone()));
                    }
                }
            }
        }
    }
    let circles: Vec<String> = edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .map(|(a, b)| {
            format!("{} <-> {}", a.strip_prefix(&src).unwrap().display(), b.strip_prefix(&src).unwrap().display())
        })
        .collect();
    assert!(edges.len() > 50, "the check sees the imports ({} edges)", edges.len());
    assert!(circles.is_empty(), "files that import each other:\n{}", circles.join("\n"));
}

/// The rooms of `src/` from the bottom up: a room may use only rooms on a lower line (and
/// itself). `config/` describes and validates the model and imports nothing of the engine; the
/// rate model is the reference the spiking model is built on and checked against, so it knows
/// nothing of the spiking model; the recorders know the task's records, not the models; the
/// library face (`api`) sits on everything it offers and the CLI on the library.
const LAYERS: &[&[&str]] = &[
    &["config", "rng", "stats"],
    &["cells"],
    &["task"],
    &["rate"],
    &["spiking", "record"],
    &["shadow", "lab"],
    &["simulation"],
    &["experiment", "bench"],
    &["validate"],
    &["api"],
    &["cli"],
];

/// The rooms a file uses: its `use crate::…` lines and every `crate::room::` path in its code
/// (comments and test modules left out).
fn rooms_used(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if t.starts_with("//") {
            continue;
        }
        let code = t.split("//").next().unwrap();
        for (i, _) in code.match_indices("crate::") {
            let room: String = code[i + 7..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !room.is_empty() {
                out.insert(room);
            }
        }
    }
    out
}

#[test]
fn no_room_imports_a_room_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let rank = |room: &str| LAYERS.iter().position(|l| l.contains(&room));
    let mut climbs = Vec::new();
    let mut seen = 0;
    for (here, file) in modules(&src) {
        let Some(room) = here.get(1) else { continue }; // lib.rs
        let Some(r_here) = rank(room) else {
            panic!("{} is in no layer of LAYERS: place the room `{room}` there", file.display())
        };
        for used in rooms_used(&std::fs::read_to_string(&file).unwrap()) {
            if &used == room {
                continue;
            }
            seen += 1;
            match rank(&used) {
                Some(r) if r < r_here => {}
                _ => climbs.push(format!("{} uses crate::{used}", file.strip_prefix(&src).unwrap().display())),
            }
        }
    }
    assert!(seen > 100, "the check sees the uses ({seen})");
    assert!(climbs.is_empty(), "imports that climb to a room at or above their own:\n{}", climbs.join("\n"));
}
