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
