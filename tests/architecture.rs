//! The arrows of the code run one way (ARCHITECTURE): no room imports a room above it, and no
//! two source files import each other. A small check over the paths of `src/`: every
//! `crate::…`, `super::…` or `self::…` path — in a `use` line or written out in the code (a
//! call such as `super::merge::read_result(…)` is an import too) — is resolved to the file of
//! the longest module prefix it names. Comments and test modules are left out.
//!
//! The checks run on an in-memory list of files (path, text), so the tests at the end can hand
//! them fixtures with a known climbing import per room and a known pair, and see each reported:
//! a check that skips a room or a kind of path fails there.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A source file: its path relative to `src/` and its text.
type SourceFile = (PathBuf, String);

/// Every `.rs` file under `src/` but `main.rs` (the binary's thin entry, not a module of the
/// library), with its text.
fn source_files(src: &Path) -> Vec<SourceFile> {
    let mut files = common::rust_sources(src);
    files.sort();
    files
        .into_iter()
        .filter(|p| p.file_name().unwrap() != "main.rs")
        .map(|p| (p.strip_prefix(src).unwrap().to_path_buf(), std::fs::read_to_string(&p).unwrap()))
        .collect()
}

/// The module path of a file (`crate::task::record`, `crate::task` for `task/mod.rs`, `crate`
/// for `lib.rs`).
fn module_of(rel: &Path) -> Vec<String> {
    let mut m: Vec<String> = vec!["crate".into()];
    m.extend(rel.with_extension("").iter().map(|c| c.to_string_lossy().into_owned()));
    if m.last().is_some_and(|l| l == "mod" || l == "lib") {
        m.pop();
    }
    m
}

/// The code of a file: comment text and everything from the first test module on removed.
fn code_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .map(str::trim)
        .take_while(|t| !t.starts_with("#[cfg(test)]")) // test modules may import what they test
        .map(|t| t.split("//").next().unwrap())
}

/// The `use` statements of a file (joined across lines), without `pub`, `use` and `;`.
fn use_statements(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for t in code_lines(text) {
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

/// Expand brace groups: `a::{b::C, d::{e, f}}` → [`a::b::C`, `a::d::e`, `a::d::f`].
fn expand(stmt: &str) -> Vec<String> {
    match stmt.find('{') {
        None => vec![stmt.to_string()],
        Some(i) => {
            let prefix = &stmt[..i];
            let inner = stmt[i + 1..].strip_suffix('}').unwrap_or(&stmt[i + 1..]);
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
            items.into_iter().filter(|x| !x.is_empty()).flat_map(|x| expand(&format!("{prefix}{x}"))).collect()
        }
    }
}

/// The paths written out in the code (outside `use` lines): each `crate::a::b`, `super::a`,
/// `self::a` that does not continue another path (`x::super::` is part of the path before).
fn inline_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in code_lines(text) {
        let rest = line.strip_prefix("pub(crate) ").or_else(|| line.strip_prefix("pub ")).unwrap_or(line);
        if rest.starts_with("use ") {
            continue; // read by use_statements, across lines
        }
        for head in ["crate::", "super::", "self::"] {
            for (i, _) in line.match_indices(head) {
                let before = line[..i].chars().next_back();
                if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
                    continue;
                }
                let path: String =
                    line[i..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':').collect();
                out.push(path);
            }
        }
    }
    out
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

/// Every import of the files: (importing file, imported module path), the module being the
/// longest prefix of the path that is a file of ours when there is one.
fn imports(files: &[SourceFile]) -> Vec<(PathBuf, Vec<String>)> {
    let mods: BTreeMap<Vec<String>, &PathBuf> = files.iter().map(|(p, _)| (module_of(p), p)).collect();
    let mut out = Vec::new();
    for (file, text) in files {
        let here = module_of(file);
        let paths = use_statements(text).into_iter().flat_map(|s| expand(&s)).chain(inline_paths(text));
        for p in paths {
            let Some(full) = resolve(&p, &here) else { continue };
            let mut target = full.clone();
            while !target.is_empty() && !mods.contains_key(&target) {
                target.pop();
            }
            out.push((file.clone(), if target.len() > 1 { target } else { full }));
        }
    }
    out
}

/// The pairs of files that import each other, as `a <-> b`; and how many file-to-file edges
/// were seen.
fn circles(files: &[SourceFile]) -> (Vec<String>, usize) {
    let mods: BTreeMap<Vec<String>, &PathBuf> = files.iter().map(|(p, _)| (module_of(p), p)).collect();
    let mut edges: BTreeSet<(PathBuf, PathBuf)> = BTreeSet::new();
    for (from, target) in imports(files) {
        if let Some(&to) = mods.get(&target) {
            if *to != from {
                edges.insert((from, to.clone()));
            }
        }
    }
    let found = edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .map(|(a, b)| format!("{} <-> {}", a.display(), b.display()))
        .collect();
    (found, edges.len())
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
    &["rate", "brzosko"],
    &["spiking", "record"],
    &["shadow", "lab"],
    &["simulation"],
    &["experiment", "bench"],
    &["validate"],
    &["api"],
    &["cli"],
];

/// The imports that climb to a room at or above the importing file's, as `file uses
/// crate::room`; how many imports between rooms were checked. An error for a file in a room
/// of no layer.
fn climbs(files: &[SourceFile], layers: &[&[&str]]) -> Result<(Vec<String>, usize), String> {
    let rank = |room: &str| layers.iter().position(|l| l.contains(&room));
    let mut found = BTreeSet::new();
    let mut seen = 0;
    for (file, target) in imports(files) {
        let here = module_of(&file);
        let Some(room) = here.get(1) else { continue }; // lib.rs
        let Some(r_here) = rank(room) else {
            return Err(format!("{} is in no layer of LAYERS: place the room `{room}` there", file.display()));
        };
        let Some(used) = target.get(1) else { continue }; // `crate` itself
        if used == room {
            continue;
        }
        seen += 1;
        match rank(used) {
            Some(r) if r < r_here => {}
            _ => {
                found.insert(format!("{} uses crate::{used}", file.display()));
            }
        }
    }
    Ok((found.into_iter().collect(), seen))
}

#[test]
fn no_two_source_files_import_each_other() {
    let files = source_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let (found, edges) = circles(&files);
    assert!(edges > 50, "the check sees the imports ({edges} edges)");
    assert!(found.is_empty(), "files that import each other:\n{}", found.join("\n"));
}

#[test]
fn no_room_imports_a_room_above_it() {
    let files = source_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let (found, seen) = climbs(&files, LAYERS).unwrap();
    assert!(seen > 100, "the check sees the uses ({seen})");
    assert!(found.is_empty(), "imports that climb to a room at or above their own:\n{}", found.join("\n"));
}

// The checks checked: fixtures with a known answer.

fn file(path: &str, text: &str) -> SourceFile {
    (PathBuf::from(path), text.to_string())
}

/// One file per room of [`LAYERS`], each with one import of a room one layer up (the top
/// layer imports a room of its own layer, a climb too), written in turn as a `use` line, a
/// `use` group, a path in the code and a `super::` path: every one must be reported, so a
/// check that skips a room, a layer or a way of writing an import fails here.
#[test]
fn the_layering_check_reports_a_climbing_import_in_every_room() {
    let mut files = vec![file("lib.rs", "pub mod everything;\n")];
    let mut expected = Vec::new();
    let mut k = 0;
    for (i, layer) in LAYERS.iter().enumerate() {
        let above = LAYERS.get(i + 1).map_or(LAYERS[i][0], |l| l[0]);
        for room in layer.iter() {
            let above = if above == *room { LAYERS[i][1 % LAYERS[i].len()] } else { above };
            if above == *room {
                continue; // a one-room top layer has nothing at or above it but itself
            }
            let text = match k % 4 {
                0 => format!("//! {room}\nuse crate::{above}::Thing;\n"),
                1 => format!("use crate::{{{above}::{{a, b}}, {room}::c}};\n"),
                2 => format!("fn f() {{\n    let x = crate::{above}::g(1); // an inline path\n}}\n"),
                // From `room/inner/deep.rs`, `super::super::super` is the crate.
                _ => format!("fn f() {{ super::super::super::{above}::g() }}\n"),
            };
            let path = if k % 4 == 3 { format!("{room}/inner/deep.rs") } else { format!("{room}/mod.rs") };
            k += 1;
            expected.push(format!("{path} uses crate::{above}"));
            files.push(file(&path, &text));
        }
    }
    // The case the audit made: rate/ importing the spiking model, in a file of its own.
    files.push(file("rate/trace.rs", "use crate::spiking::calibration::credit_profile;\n"));
    expected.push("rate/trace.rs uses crate::spiking".into());
    // Imports that do not climb are not reported.
    files.push(file("cli/run.rs", "use crate::api::run;\nuse crate::cli::helpers;\nuse std::fs;\n"));
    files.push(file("task/trial.rs", "use super::arena::Arena;\nuse crate::config::TaskConfig; // crate::cli::x\n"));
    files.push(file("task/arena.rs", "fn f() {}\n#[cfg(test)]\nmod tests { use crate::api::x; }\n"));
    let (found, _) = climbs(&files, LAYERS).unwrap();
    expected.sort();
    expected.dedup();
    assert_eq!(found, expected, "the climbing imports of the fixture");
    assert!(expected.len() >= LAYERS.iter().map(|l| l.len()).sum::<usize>(), "one per room");
}

#[test]
fn the_layering_check_refuses_a_room_of_no_layer() {
    let files = vec![file("newroom/mod.rs", "use crate::config::X;\n")];
    let e = climbs(&files, LAYERS).unwrap_err();
    assert!(e.contains("newroom"), "{e}");
}

/// Two files that import each other through a `use` line, through a path written in the code
/// (the form the merge ↔ runner pair of the experiment folder had) and through `super::`: each
/// pair reported, a one-way import not.
#[test]
fn the_circle_check_reports_files_that_import_each_other() {
    let files = vec![
        file("lib.rs", "pub mod experiment;\n"),
        file("experiment/mod.rs", "pub mod merge;\npub mod runner;\npub mod plan;\npub mod summary;\n"),
        file("experiment/merge.rs", "use super::runner::{stored_experiment, EXPERIMENT_FILE};\n"),
        file("experiment/runner.rs", "pub fn f() -> bool {\n    super::merge::read_result(p, r, d).is_ok()\n}\n"),
        file("experiment/plan.rs", "use crate::experiment::summary::Summary;\n"),
        file("experiment/summary.rs", "fn g() { let s = crate::experiment::plan::Plan::new(); }\n"),
        file("experiment/oneway.rs", "use super::plan::Plan;\n"),
    ];
    let (found, _) = circles(&files);
    assert_eq!(found, ["experiment/merge.rs <-> experiment/runner.rs", "experiment/plan.rs <-> experiment/summary.rs"]);
}
