//! The boundaries of the library face: the core crate never depends on pyo3 or numpy, and the
//! Python bindings reach the core only through `spikenav::api` (ARCHITECTURE, "Examples to
//! follow") — and the command line's entry point, which the wheel's `spikenav` command runs.

use std::path::Path;

fn read(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).expect(rel)
}

#[test]
fn the_core_crate_does_not_depend_on_python() {
    let manifest: toml::Table = read("Cargo.toml").parse().expect("Cargo.toml parses");
    for section in ["dependencies", "dev-dependencies", "build-dependencies"] {
        if let Some(deps) = manifest.get(section).and_then(|d| d.as_table()) {
            for name in ["pyo3", "numpy"] {
                assert!(!deps.contains_key(name), "Cargo.toml [{section}] has {name}: only bindings/python may");
            }
        }
    }
}

#[test]
fn the_bindings_see_only_the_api() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bindings/python/src");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).expect("bindings/python/src") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("source");
        for (i, line) in text.lines().enumerate() {
            let mut rest = line;
            while let Some(k) = rest.find("spikenav::") {
                let after = &rest[k + "spikenav::".len()..];
                // The one exception: the `spikenav` command the wheel installs is the command
                // line itself (`spikenav::cli::main_from`), so that one build serves both.
                assert!(
                    after.starts_with("api") || after.starts_with("cli::main_from("),
                    "{}:{}: `spikenav::{}` reaches past the API",
                    path.display(),
                    i + 1,
                    after.split(|c: char| !c.is_alphanumeric() && c != '_').next().unwrap_or("")
                );
                rest = after;
            }
        }
        checked += 1;
    }
    assert!(checked > 0, "no bindings source found in {}", dir.display());
}
