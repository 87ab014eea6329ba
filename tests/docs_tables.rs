//! The result tables in the docs are the data's: `scripts/tables.py --check` regenerates every
//! `<!-- generated: tables.py … -->` block of README.md and docs/*.md from the committed
//! summaries under docs/results/ and fails naming each block whose text differs, or whose
//! summary was made from model parameters that differ from today's models/*.toml. Beside it,
//! `scripts/check-links.py`: every relative link and image of the docs resolves from its page.

mod common;

use common::{describe, venv_python};
use std::process::Command;

fn script(name: &str) -> String {
    format!("{}/scripts/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn generated_tables_match_their_summaries_and_the_models() {
    let out = Command::new(venv_python()).args([script("tables.py"), "--check".into()]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", describe("scripts/tables.py --check", &out));
    let blocks: usize =
        text.split(" generated blocks").next().and_then(|s| s.trim().rsplit('\n').next()?.parse().ok()).unwrap();
    assert!(blocks >= 1, "the docs hold generated blocks: {text}");
}

#[test]
fn every_link_and_image_of_the_docs_resolves() {
    let out = Command::new("python3").arg(script("check-links.py")).output().unwrap();
    assert!(out.status.success(), "{}", describe("scripts/check-links.py", &out));
}

/// The tuned report of both models and the rate model's fixed-η runs on the same seeds.
const REPORT: &str = "docs/results/delay_tau/report.h5";
const FIXED: &str = "docs/results/delay_tau/fixed_rate.h5";

/// `tables.py ARGS…` run from the repository root: its stdout, which must be a success.
fn tables(args: &[&str]) -> String {
    let out = Command::new(venv_python())
        .arg(script("tables.py"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", describe(&format!("tables.py {}", args.join(" ")), &out));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The body rows of a Markdown table, split into trimmed cells.
fn rows(table: &str) -> Vec<Vec<String>> {
    table
        .lines()
        .skip(2)
        .filter(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// The leading number of a cell ("13.1 ± 4.8 (17/20)", "−6.5 [−12.4, −0.5]").
fn lead(cell: &str) -> f64 {
    cell.split_whitespace().next().unwrap().replace('\u{2212}', "-").parse().unwrap()
}

#[test]
fn tuned_kind_pairs_the_same_runs_and_differences_add_up() {
    let t = tables(&["tuned", REPORT, FIXED, "--models", "rate"]);
    let body = rows(&t);
    assert_eq!(body.len(), 42, "6 D × 7 τ_c cells of the rate model: {t}");
    let (mut same, mut paired) = (0, 0);
    for r in &body {
        let (fixed, tuned, diff) = (&r[3], &r[4], &r[5]);
        if diff == "(same runs)" {
            // Chosen factor 1: the report re-ran the fixed-η runs, so every figure is the same.
            assert_eq!(fixed, tuned, "{r:?}");
            same += 1;
        } else {
            // The paired mean is the difference of the two means (each rounded to 0.1).
            assert!((lead(diff) - (lead(tuned) - lead(fixed))).abs() <= 0.1 + 1e-9, "{r:?}");
            paired += 1;
        }
    }
    assert!(same > 0 && paired > 0, "both kinds of cell occur: {t}");
}

#[test]
fn grid_and_latency_kinds_agree_with_delay_tau_py() {
    // analysis/delay_tau.py recomputes trials to criterion and latency / optimal from /runs;
    // tables.py takes trials to criterion from the summary's /groups (the Rust statistics).
    let dir = common::scratch("docs_tables_delay_tau");
    let out = Command::new(venv_python())
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/analysis/delay_tau.py"))
        .args([FIXED, "--table", "-o"])
        .arg(dir.join("d.png"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", describe("analysis/delay_tau.py --table", &out));
    let text = String::from_utf8_lossy(&out.stdout);
    let grid = tables(&["grid", FIXED]);
    let latency = tables(&["latency", FIXED, "--rows", "learning.dopamine_delay_ms", "--cols", "learning.tau_c_ms"]);
    for (what, table) in [("trials to criterion", &grid), ("latency / optimal", &latency)] {
        assert!(text.contains(table.trim_end()), "{what} differs from delay_tau.py --table:\n{table}\n---\n{text}");
    }
    let sel = tables(&["selection", REPORT]);
    assert_eq!(rows(&sel).len(), 84, "{sel}");
    assert_eq!(rows(&sel).iter().filter(|r| r.iter().any(|c| c.starts_with("**"))).count(), 84, "one chosen per cell");
}

#[test]
fn rules_kind_applies_the_runners_rule_and_agrees_with_the_holdout_kind() {
    // tables.py re-implements the selection rule to judge other margins; at the runner's own
    // margin (the report's /tune/@switch_margin_se) it must make the runner's choices, so its
    // count of cells slower than the held-back best equals that of the holdout table, which
    // reads the runner's choices.
    let dir = "docs/results/tau_sweep";
    let (sel, held, rep) = (format!("{dir}/selection.h5"), format!("{dir}/holdout.h5"), format!("{dir}/report.h5"));
    let margin = hdf5::File::open(&rep)
        .unwrap()
        .group("tune")
        .unwrap()
        .attr("switch_margin_se")
        .unwrap()
        .read_scalar::<f64>()
        .unwrap();
    let rules = tables(&["rules", &sel, &held, "--margins", &margin.to_string()]);
    let worse_by_rule: usize = rows(&rules)[0][1].parse().unwrap();
    let holdout = tables(&["holdout", &rep, &held]);
    let worse = rows(&holdout)
        .iter()
        .filter(|r| {
            let d = &r[r.len() - 1];
            d != "(same)" && lead(d.split('[').nth(1).unwrap().split(',').next().unwrap()) > 0.0
        })
        .count();
    assert_eq!(worse_by_rule, worse, "{rules}\n{holdout}");
    assert_eq!(rows(&holdout).len(), 16, "{holdout}");
    // Cell by cell: tables.py's rule at the runner's margin on the selection stage's runs picks
    // the candidate the runner chose (/tune/chosen_index of the report).
    let code = format!(
        "import sys, h5py; sys.path.insert(0, 'scripts'); import tables as t\n\
         s = t.candidate_cells('{sel}')\n\
         got = [t.choose(c, s['factors'], {margin:?}) for c in s['cells']]\n\
         want = list(h5py.File('{rep}')['tune/chosen_index'][()])\n\
         assert got == want, (got, want)\nprint(len(got))"
    );
    let out = Command::new(venv_python()).args(["-c", &code]).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap();
    assert!(out.status.success(), "{}", describe("tables.choose against /tune/chosen_index", &out));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "16");
}

/// `grid --holdout` (tables.py's reading of the held-back stage, cell by cell), the tuned
/// table's replication column and `analysis/delay_tau.py --holdout` (its own reading of the
/// same file, from /runs) give each cell the same held-back figures at its chosen η.
#[test]
fn the_replication_reads_the_same_in_the_grid_the_tuned_table_and_delay_tau_py() {
    const HELD: &str = "docs/results/delay_tau/holdout.h5";
    let spiking_fixed = "docs/results/delay_tau/fixed_spiking.h5";
    let tuned = tables(&["tuned", REPORT, FIXED, spiking_fixed, "--holdout", HELD]);
    let body = rows(&tuned);
    assert_eq!(body.len(), 84, "{tuned}");
    // (model, D, τ_c) → "mean (reached/n)" of the replication column.
    let replication: std::collections::BTreeMap<(String, String, String), String> = body
        .iter()
        .map(|r| {
            let cell = &r[r.len() - 1];
            let (mean, count) = (lead(cell), cell.rsplit('(').next().unwrap().trim_end_matches(')'));
            ((r[0].clone(), r[1].clone(), r[2].clone()), format!("{mean:.1} ({count})"))
        })
        .collect();
    let dir = common::scratch("docs_tables_replication");
    let py = Command::new(venv_python())
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/analysis/delay_tau.py"))
        .args([REPORT, "--holdout", HELD, "--table", "-o"])
        .arg(dir.join("d.png"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(py.status.success(), "{}", describe("analysis/delay_tau.py --holdout", &py));
    let py = String::from_utf8_lossy(&py.stdout).into_owned();
    let mut checked = 0;
    for model in ["rate", "spiking"] {
        let grid = tables(&["grid", REPORT, "--models", model, "--no-ci", "--holdout", HELD]);
        let taus: Vec<String> =
            grid.lines().next().unwrap().trim_matches('|').split('|').skip(1).map(|c| c.trim().into()).collect();
        // delay_tau.py's replication table of this model: the first table after its heading.
        let heading = format!("### {model}, replication on the held-back seeds");
        let section = py.split(&heading).nth(1).unwrap_or_else(|| panic!("no {heading:?} in:\n{py}"));
        let py_rows = rows(&section.lines().skip(2).collect::<Vec<_>>().join("\n"));
        for (r, py_row) in rows(&grid).iter().zip(&py_rows) {
            assert_eq!(r[0], py_row[0], "the same D rows");
            for (j, tau) in taus.iter().enumerate() {
                let held = r[j + 1].split("; held back ").nth(1).unwrap();
                let want = &replication[&(model.to_string(), r[0].clone(), tau.clone())];
                assert_eq!(held, want, "{model} D {} τ_c {tau}: grid vs tuned", r[0]);
                let p = &py_row[j + 1];
                let count = p.split('(').nth(1).unwrap().split(')').next().unwrap();
                assert_eq!(
                    format!("{:.1} ({count})", lead(p)),
                    *want,
                    "{model} D {} τ_c {tau}: delay_tau.py vs tuned",
                    r[0]
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 84);
}

/// `analysis/lateral.py --holdout` (its own reading of the held-back stage, from /runs) gives
/// each condition the held-back figures of the tuned table's replication column.
#[test]
fn lateral_py_replication_agrees_with_the_tuned_table() {
    const L: &str = "docs/results/lateral";
    let (rep, fixed, held) = (format!("{L}/report.h5"), format!("{L}/fixed.h5"), format!("{L}/holdout.h5"));
    let tuned = tables(&["tuned", &rep, &fixed, "--holdout", &held]);
    let py = Command::new(venv_python())
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/analysis/lateral.py"))
        .args([rep.as_str(), "--holdout", held.as_str(), "--table"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(py.status.success(), "{}", describe("analysis/lateral.py --holdout", &py));
    let py = String::from_utf8_lossy(&py.stdout).into_owned();
    let held_rows = rows(
        py.split("at each condition's chosen η")
            .nth(1)
            .unwrap_or_else(|| panic!("no replication in:\n{py}"))
            .trim_start(),
    );
    let body = rows(&tuned);
    assert_eq!(body.len(), 5, "{tuned}");
    for (t, p) in body.iter().zip(&held_rows) {
        assert_eq!(t[0], p[0], "the same conditions in the same order");
        let want = &t[t.len() - 1];
        let count = p[3].clone();
        assert_eq!(
            format!("{:.1} ({count})", lead(&p[2])),
            format!("{:.1} ({})", lead(want), want.rsplit('(').next().unwrap().trim_end_matches(')')),
            "{}",
            t[0]
        );
    }
}
