//! Every leaf of every shipped model, experiment and protocol file (found by globbing
//! `models/*.toml`, `experiments/*.toml`, `protocols/*.toml`, so a parameter or a file added
//! tomorrow is covered the day it lands) is mutated in turn — NaN, +inf, −inf, negated, zero, a
//! string, a huge value, an empty list, an unknown key beside it — and the binary is run on the
//! mutated file with a small workload appended (few trials, a low step limit, unless the
//! mutated key is that one; a tuned experiment's `[tune]` dropped unless the leaf is in it, and
//! then reduced to one candidate and one selection and held-back seed, see [`small_tuning`]; an
//! experiment's axes reduced to their ends unless the leaf is in one, see [`small_grid`]). Each
//! case must end in one of three ways:
//!
//! - **refused**: non-zero exit, the message names the mutated key, nothing written;
//! - **diverged**: the run stopped with the divergence error, no finished file written;
//! - **accepted**: exit 0, the output readable, its weights, δ and positions finite;
//!
//! and never in a panic, an abort, a signal or a hang (a per-case time limit); a NaN or an
//! infinity, wherever it is put, is always refused. The counts per
//! file and class are printed (`cargo test --release --test mutation_walk -- --nocapture`).

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A case that takes longer than this (on a loaded 2-core machine) is a hang.
const CASE_TIME_LIMIT: Duration = Duration::from_secs(60);
/// The workload appended to every model run / experiment unless the mutated key is its own.
const TRIALS: &str = "2";
const MAX_STEPS: i64 = 30;
/// A Brzosko et al. 2017 trial's timeout in the walk (ms; 1 ms steps, above its 300 ms post-reward pause).
const BRZOSKO_TIMEOUT_MS: i64 = 1000;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Model,
    Experiment,
    Protocol,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Mutation {
    Nan,
    PosInf,
    NegInf,
    Negative,
    Zero,
    Str,
    Huge,
    EmptyList,
    UnknownKey,
}

const MUTATIONS: [Mutation; 9] = [
    Mutation::Nan,
    Mutation::PosInf,
    Mutation::NegInf,
    Mutation::Negative,
    Mutation::Zero,
    Mutation::Str,
    Mutation::Huge,
    Mutation::EmptyList,
    Mutation::UnknownKey,
];

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// `a.b[2].c`, as error messages name array elements.
fn path_string(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// `a.b.c`: the keys only, as `--set` names them.
fn key_string(path: &[Seg]) -> String {
    path.iter()
        .filter_map(|s| match s {
            Seg::Key(k) => Some(k.as_str()),
            Seg::Index(_) => None,
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// Every leaf: every non-table value, and every element of every array (arrays are leaves
/// themselves too).
fn leaves(v: &toml::Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                path.push(Seg::Key(k.clone()));
                leaves(x, path, out);
                path.pop();
            }
        }
        toml::Value::Array(a) => {
            if !a.iter().all(|x| x.is_table()) {
                out.push(path.clone());
            }
            for (i, x) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                leaves(x, path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

fn slot<'a>(doc: &'a mut toml::Value, path: &[Seg]) -> &'a mut toml::Value {
    let mut node = doc;
    for seg in path {
        node = match seg {
            Seg::Key(k) => node.as_table_mut().unwrap().get_mut(k).unwrap(),
            Seg::Index(i) => &mut node.as_array_mut().unwrap()[*i],
        };
    }
    node
}

/// The mutated document, and the key an error must name (the unknown key's own name for
/// `UnknownKey`). `None` when the mutation does not apply (an unknown key beside an array
/// element).
fn mutate(doc: &toml::Value, path: &[Seg], m: Mutation) -> Option<(toml::Value, String)> {
    let mut d = doc.clone();
    if m == Mutation::UnknownKey {
        let Some(Seg::Key(k)) = path.last() else { return None };
        let name = format!("{k}_unknown_key");
        slot(&mut d, &path[..path.len() - 1]).as_table_mut()?.insert(name.clone(), toml::Value::Integer(1));
        return Some((d, name));
    }
    let leaf = slot(&mut d, path);
    let new = match (m, &*leaf) {
        (Mutation::Nan, _) => toml::Value::Float(f64::NAN),
        (Mutation::PosInf, _) => toml::Value::Float(f64::INFINITY),
        (Mutation::NegInf, _) => toml::Value::Float(f64::NEG_INFINITY),
        (Mutation::Negative, toml::Value::Integer(i)) => toml::Value::Integer(if *i == 0 { -1 } else { -i.abs() }),
        (Mutation::Negative, toml::Value::Float(x)) => toml::Value::Float(if *x == 0.0 { -1.0 } else { -x.abs() }),
        (Mutation::Negative, _) => toml::Value::Integer(-1),
        (Mutation::Zero, toml::Value::Float(_)) => toml::Value::Float(0.0),
        (Mutation::Zero, _) => toml::Value::Integer(0),
        (Mutation::Str, _) => toml::Value::String("not a number".into()),
        (Mutation::Huge, toml::Value::Integer(_)) => toml::Value::Integer(1_000_000_000_000_000),
        (Mutation::Huge, _) => toml::Value::Float(1e300),
        (Mutation::EmptyList, _) => toml::Value::Array(vec![]),
        (Mutation::UnknownKey, _) => unreachable!(),
    };
    *leaf = new;
    Some((d, path_string(path)))
}

struct Case {
    kind: Kind,
    file: String,
    path: Vec<Seg>,
    mutation: Mutation,
    text: String,
    /// What the error must name: the exact path or the keys-only path (or the unknown key).
    names: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Refused,
    Diverged,
    Accepted,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn glob(dir: &str) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(repo().join(dir)) else { return vec![] };
    let mut v: Vec<PathBuf> =
        rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    v.sort();
    v
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for (kind, dir) in [(Kind::Model, "models"), (Kind::Experiment, "experiments"), (Kind::Protocol, "protocols")] {
        for file in glob(dir) {
            let text = std::fs::read_to_string(&file).unwrap();
            let doc = toml::Value::Table(toml::from_str(&text).unwrap());
            let mut ls = Vec::new();
            leaves(&doc, &mut vec![], &mut ls);
            for path in ls {
                for m in MUTATIONS {
                    let Some((d, name)) = mutate(&doc, &path, m) else { continue };
                    // The exact path, the keys-only path, or the key itself (a relation such
                    // as `v_threshold_mv > v_reset_mv` names the other side by its own name).
                    let last = path.iter().rev().find_map(|s| match s {
                        Seg::Key(k) => Some(k.clone()),
                        Seg::Index(_) => None,
                    });
                    // A quoted dotted key (`set = { "learning.tau_c_ms" = … }`) is also named by its
                    // last part, and an array element of tables by the element (`models[0]`).
                    let tail = last.as_ref().and_then(|l| l.rsplit('.').next().map(str::to_string));
                    let element = path
                        .iter()
                        .rposition(|s| matches!(s, Seg::Index(_)))
                        .filter(|&i| i + 1 < path.len())
                        .map(|i| path_string(&path[..=i]));
                    let names = match m {
                        Mutation::UnknownKey => vec![name],
                        _ => [Some(name), Some(key_string(&path)), last, tail, element].into_iter().flatten().collect(),
                    };
                    out.push(Case {
                        kind,
                        file: format!("{dir}/{}", file.file_name().unwrap().to_string_lossy()),
                        path: path.clone(),
                        mutation: m,
                        text: toml::to_string(&d).unwrap(),
                        names,
                    });
                }
            }
        }
    }
    out
}

/// Run `args` with a time limit; (exit code, stderr). `Err` for a signal or a hang.
fn run_limited(args: &[String]) -> Result<(i32, String), String> {
    let mut child = spikenav()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("spawning: {e}"))?;
    let mut stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut s).ok();
        tx.send(s).ok();
    });
    // The child's stderr closes when it exits: wait for that instead of polling in fixed
    // sleeps (a refused case takes ≈ 8 ms, and a 5 ms poll added up to that again to each).
    let deadline = Instant::now() + CASE_TIME_LIMIT;
    let err = rx.recv_timeout(CASE_TIME_LIMIT);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let err = match &err {
                Ok(e) => e.clone(),
                Err(_) => rx.recv().unwrap_or_default(),
            };
            return match status.code() {
                Some(c) => Ok((c, err)),
                None => Err(format!("killed by a signal ({status}): {err}")),
            };
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            return Err(format!("no answer in {CASE_TIME_LIMIT:?} (a hang)"));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Every regular file under `p` (or `p` itself).
fn files_under(p: &Path) -> Vec<PathBuf> {
    if p.is_file() {
        return vec![p.to_path_buf()];
    }
    let Ok(rd) = std::fs::read_dir(p) else { return vec![] };
    rd.filter_map(|e| e.ok()).flat_map(|e| files_under(&e.path())).collect()
}

/// A run file: readable, with the tables a run file has, and finite where a run must be.
fn check_run_file(path: &Path) -> Result<(), String> {
    let f = hdf5::File::open(path).map_err(|e| format!("{}: unreadable: {e}", path.display()))?;
    let read = |name: &str| -> Result<Vec<f64>, String> {
        f.dataset(name).and_then(|d| d.read_raw::<f64>()).map_err(|e| format!("{}: {name}: {e}", path.display()))
    };
    f.dataset("trials/latency").map_err(|e| format!("{}: trials/latency: {e}", path.display()))?;
    for name in ["weights/final", "steps/delta", "steps/position_cm"] {
        if let Some(x) = read(name)?.iter().find(|x| !x.is_finite()) {
            return Err(format!("{}: {name} holds {x}", path.display()));
        }
    }
    Ok(())
}

/// Any HDF5 file: opens and every dataset reads.
fn check_readable(path: &Path) -> Result<(), String> {
    fn walk(g: &hdf5::Group) -> hdf5::Result<()> {
        for d in g.datasets()? {
            if d.dtype()?.is::<f64>() {
                d.read_raw::<f64>()?;
            }
        }
        for sub in g.groups()? {
            walk(&sub)?;
        }
        Ok(())
    }
    let f = hdf5::File::open(path).map_err(|e| format!("{}: unreadable: {e}", path.display()))?;
    walk(&f).map_err(|e| format!("{}: {e}", path.display()))
}

/// A tuned experiment (`[tune]`) runs a selection stage first, candidates × selection seeds runs
/// per cell (× 8 for the shipped files). A mutated leaf outside `[tune]` is checked as today, on
/// the experiment without it (the fixed-η experiment, `--fixed-eta`): the selection adds nothing
/// to how that leaf is read or refused, and would double the walk's time. A mutated `[tune]` leaf
/// runs the whole tuned experiment, selection, choice and report, with one candidate (factor 1)
/// and one selection and one held-back seed, unless the mutated key is that one (then the mutated count is kept, or
/// of the candidates the mutated list, or the mutated element alone, with the other reduced).
fn small_tuning(text: &str, path: &[Seg]) -> String {
    let key = key_string(path);
    let own = |k: &str| key == k || key.starts_with(&format!("{k}."));
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    if !own("tune") {
        return match doc.remove("tune") {
            Some(_) => toml::to_string(&doc).unwrap(),
            None => text.to_string(),
        };
    }
    let Some(tune) = doc.get_mut("tune").and_then(|t| t.as_table_mut()) else { return text.to_string() };
    let element = match path.last() {
        Some(Seg::Index(i)) if own("tune.factors") => tune["factors"].as_array().and_then(|a| a.get(*i)).cloned(),
        _ => None,
    };
    if let Some(x) = element {
        tune.insert("factors".into(), toml::Value::Array(vec![x]));
    } else if !own("tune.factors") && tune.contains_key("factors") {
        tune.insert("factors".into(), toml::Value::Array(vec![toml::Value::Float(1.0)]));
    }
    if !own("tune.selection_seeds") && tune.contains_key("selection_seeds") {
        tune.insert("selection_seeds".into(), toml::Value::Integer(1));
    }
    if !own("tune.holdout_seeds") && tune.contains_key("holdout_seeds") {
        tune.insert("holdout_seeds".into(), toml::Value::Integer(1));
    }
    toml::to_string(&doc).unwrap()
}

/// An experiment's sweep reduced to the ends of each axis: every `[[axis]]` keeps its first and
/// last value (the extremes of a shipped sweep, where its numerics are hardest: the longest tag
/// and delay, the shortest), so a case still runs a grid of several points per axis and model,
/// and the summary's tables across them, at a tenth of the runs of `delay_tau`'s 84. A mutated
/// element of an axis's values is kept between its axis's ends (so it still meets a neighbour on
/// each side: a duplicate of an end is still refused); any other leaf of an axis (its key, its
/// values as a whole, a key beside them) keeps that axis whole.
fn small_grid(text: &str, path: &[Seg]) -> String {
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    let Some(axes) = doc.get_mut("axis").and_then(|a| a.as_array_mut()) else { return text.to_string() };
    let (whole, element) = match path {
        [Seg::Key(a), Seg::Index(i), Seg::Key(v), Seg::Index(k)] if a == "axis" && v == "values" => {
            (None, Some((*i, *k)))
        }
        [Seg::Key(a), Seg::Index(i), ..] if a == "axis" => (Some(*i), None),
        [Seg::Key(a)] if a == "axis" => return text.to_string(),
        _ => (None, None),
    };
    for (i, axis) in axes.iter_mut().enumerate() {
        if Some(i) == whole {
            continue;
        }
        let Some(values) = axis.get_mut("values").and_then(|v| v.as_array_mut()) else { continue };
        let Some(last) = values.len().checked_sub(1) else { continue };
        let mut keep = match element {
            Some((j, k)) if j == i => vec![0, k, last],
            _ => vec![0, last],
        };
        keep.dedup();
        *values = keep.into_iter().map(|x| values[x].clone()).collect();
    }
    toml::to_string(&doc).unwrap()
}

/// The key that keeps a case's trials short, and its value: the step limit of the 2003 models,
/// the trial timeout of a Brzosko et al. 2017 model (a model kind without `[task]`).
fn trial_cap(model_text: &str) -> (&'static str, i64) {
    let doc: toml::Table = toml::from_str(model_text).unwrap_or_default();
    if doc.contains_key("brzosko") {
        ("brzosko.task.timeout_ms", BRZOSKO_TIMEOUT_MS)
    } else {
        ("task.max_steps", MAX_STEPS)
    }
}

/// [`trial_cap`] of the models an experiment names (the shipped experiments use one kind each).
fn experiment_trial_cap(experiment_text: &str) -> (&'static str, i64) {
    let doc: toml::Table = toml::from_str(experiment_text).unwrap_or_default();
    let paths = doc.get("models").and_then(|m| m.as_array()).into_iter().flatten();
    for p in paths.filter_map(|m| m.get("path")?.as_str()) {
        if let Ok(text) = std::fs::read_to_string(repo().join(p)) {
            return trial_cap(&text);
        }
    }
    ("task.max_steps", MAX_STEPS)
}

fn run_case(case: &Case, n: usize, root: &Path) -> Result<Class, String> {
    let dir = root.join(format!("case{n:05}"));
    let mutated = key_string(&case.path);
    let own = |key: &str| mutated == key || mutated.starts_with(&format!("{key}."));
    let (input, out, args) = match case.kind {
        Kind::Model => {
            std::fs::create_dir_all(&dir).unwrap();
            let input = dir.join("model.toml");
            let out = dir.join("out/run.h5");
            let mut args = vec!["run".into(), s(&input).into(), "--trials".into(), TRIALS.into()];
            let (cap, value) = trial_cap(&case.text);
            if !own(cap) {
                args.extend(["--set".into(), format!("{cap}={value}")]);
            }
            args.extend(["--out".into(), s(&out).into()]);
            (input, out, args)
        }
        Kind::Experiment => {
            // Experiments name models relative to the repository root, the parent of their
            // folder: give the case a root of its own that links to the real models.
            std::fs::create_dir_all(dir.join("experiments")).unwrap();
            std::os::unix::fs::symlink(repo().join("models"), dir.join("models")).unwrap();
            let input = dir.join("experiments").join(Path::new(&case.file).file_name().unwrap());
            let out = dir.join("out");
            let mut args = vec!["experiment".into(), s(&input).into(), "--out".into(), s(&out).into()];
            args.extend(["--jobs".into(), "1".into()]);
            if !own("trials") {
                args.extend(["--trials".into(), TRIALS.into()]);
            }
            if !own("seeds") {
                args.extend(["--seeds".into(), "1".into()]);
            }
            (input, out, args)
        }
        Kind::Protocol => {
            std::fs::create_dir_all(dir.join("out")).unwrap();
            let input = dir.join("protocol.toml");
            let out = dir.join("out/protocol.h5");
            (input.clone(), out.clone(), vec!["protocol".into(), s(&input).into(), "--out".into(), s(&out).into()])
        }
    };
    let mut text = case.text.clone();
    if case.kind == Kind::Experiment && !own("set") {
        let mut doc: toml::Table = toml::from_str(&text).unwrap();
        let set = doc.entry("set").or_insert_with(|| toml::Value::Table(Default::default()));
        if let Some(t) = set.as_table_mut() {
            let (cap, value) = experiment_trial_cap(&text);
            t.insert(cap.into(), toml::Value::Integer(value));
        }
        text = toml::to_string(&doc).unwrap();
    }
    if case.kind == Kind::Experiment {
        text = small_grid(&small_tuning(&text, &case.path), &case.path);
    }
    std::fs::write(&input, &text).unwrap();
    let (code, err) = run_limited(&args)?;
    if err.contains("panicked") || code == 101 {
        return Err(format!("panicked (exit {code}): {err}"));
    }
    // Everything the command wrote (run files are written beside their final name).
    let written = files_under(&dir.join("out"));
    if code == 0 {
        let h5: Vec<&PathBuf> = written.iter().filter(|p| p.extension().is_some_and(|e| e == "h5")).collect();
        if h5.is_empty() {
            return Err(format!("exit 0 but no .h5 file at {}", out.display()));
        }
        for p in h5 {
            match case.kind {
                Kind::Experiment if p.file_name().is_some_and(|n| n == "summary.h5") => check_readable(p)?,
                Kind::Model | Kind::Experiment => check_run_file(p)?,
                Kind::Protocol => check_readable(p)?,
            }
        }
        return Ok(Class::Accepted);
    }
    if err.contains("the run diverged") {
        // The diverged run left only its temporary file; in an experiment other runs may
        // have finished, but no summary may be written.
        let unfinished: Vec<&PathBuf> =
            written.iter().filter(|p| p.to_string_lossy().ends_with(".h5.tmp") && err.contains(s(p))).collect();
        let finished = |p: &&PathBuf| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name == "summary.h5" || (case.kind != Kind::Experiment && name.ends_with(".h5"))
        };
        if unfinished.is_empty() {
            return Err(format!("diverged, but the error names no .h5.tmp file that exists: {err}"));
        }
        if let Some(p) = written.iter().find(finished) {
            return Err(format!("diverged, yet a finished file {} exists: {err}", p.display()));
        }
        for tmp in unfinished {
            let fin = PathBuf::from(tmp.to_string_lossy().trim_end_matches(".tmp"));
            if fin.exists() {
                return Err(format!("diverged, yet its finished file {} exists: {err}", fin.display()));
            }
        }
        return Ok(Class::Diverged);
    }
    if !case.names.iter().any(|n| err.contains(n.as_str())) {
        return Err(format!("refused (exit {code}) without naming {:?}: {err}", case.names));
    }
    if !written.is_empty() {
        return Err(format!("refused, yet wrote {written:?}: {err}"));
    }
    Ok(Class::Refused)
}

/// A case's index, how it ended and how long it took.
type Outcome = (usize, Result<Class, String>, Duration);

#[test]
fn every_leaf_of_every_shipped_file_is_refused_by_name_or_runs_finite() {
    let t0 = Instant::now();
    let cases = cases();
    let root = scratch("mutation_walk");
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Outcome>> = Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let t = Instant::now();
                let r = run_case(case, i, &root);
                let took = t.elapsed();
                if r.is_ok() {
                    std::fs::remove_dir_all(root.join(format!("case{i:05}"))).ok();
                }
                let mut done = results.lock().unwrap();
                done.push((i, r, took));
                // A line per tenth of the cases (seen with --nocapture, as scripts/test.sh runs it).
                if done.len().is_multiple_of(cases.len().div_ceil(10)) {
                    println!(
                        "mutation walk: {} of {} cases ({:.0} s)",
                        done.len(),
                        cases.len(),
                        t0.elapsed().as_secs_f64()
                    );
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    let mut counts: BTreeMap<(String, Class), usize> = BTreeMap::new();
    let mut by_mutation: BTreeMap<(Mutation, Class), usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut time_per_file: BTreeMap<String, (usize, Duration)> = BTreeMap::new();
    for (i, r, took) in &results {
        let c = &cases[*i];
        let t = time_per_file.entry(c.file.clone()).or_default();
        t.0 += 1;
        t.1 += *took;
        match r {
            Ok(class) => {
                *counts.entry((c.file.clone(), *class)).or_default() += 1;
                *by_mutation.entry((c.mutation, *class)).or_default() += 1;
                // No parameter of any kind can run with a NaN or an infinity in it: such a
                // case must be refused (this also holds the reductions of `small_grid` and
                // `small_tuning` to keeping the mutated leaf in what runs).
                let non_finite = matches!(c.mutation, Mutation::Nan | Mutation::PosInf | Mutation::NegInf);
                if non_finite && *class != Class::Refused {
                    failures.push(format!(
                        "{} {} {:?}: {class:?}, not refused",
                        c.file,
                        path_string(&c.path),
                        c.mutation
                    ));
                }
            }
            Err(e) => failures.push(format!("{} {} {:?}: {e}", c.file, path_string(&c.path), c.mutation)),
        }
    }
    println!("{} cases in {:.1} s on {threads} threads", cases.len(), t0.elapsed().as_secs_f64());
    for ((file, class), n) in &counts {
        println!("  {file:<28} {class:?}: {n}");
    }
    for ((m, class), n) in &by_mutation {
        println!("  {m:?} {class:?}: {n}");
    }
    println!("wall time per file (summed over the cases):");
    for (file, (n, t)) in &time_per_file {
        println!("  {file:<28} {n} cases, {:.1} s", t.as_secs_f64());
    }
    let mut slowest: Vec<&Outcome> = results.iter().collect();
    slowest.sort_by_key(|r| std::cmp::Reverse(r.2));
    println!("slowest cases:");
    for (i, r, took) in slowest.iter().take(8) {
        let c = &cases[*i];
        println!(
            "  {:.2} s {} {} {:?}: {:?}",
            took.as_secs_f64(),
            c.file,
            path_string(&c.path),
            c.mutation,
            r.as_ref().ok()
        );
    }
    std::fs::write(root.join("failures.txt"), failures.join("\n")).unwrap();
    let kinds: Vec<Kind> = cases.iter().map(|c| c.kind).collect();
    assert!(kinds.contains(&Kind::Model) && kinds.contains(&Kind::Experiment), "no shipped files found");
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.iter().take(40).cloned().collect::<Vec<_>>().join("\n")
    );
}
