#!/usr/bin/env bash
# The whole test suite, on a fresh Debian machine with the Rust toolchain: installs what is
# missing (libhdf5-dev and pkg-config via apt, the analysis venv via pip and the Python package
# `spikenav` built into it with maturin; the SLURM test installs slurm-wlm and munge itself),
# then runs formatting, lints, the API docs (no broken link) and every test in release mode (the statistical and learning
# tests need optimised code), then the Python package's tests and the quick-start notebook
# (pytest, python/tests), and the docs site (scripts/docs-site.sh: mkdocs --strict, the Python
# API reference from the docstrings).
# A line per stage on stderr ("test.sh [k/7] …", with the time since the start), then that
# stage's own output (cargo's progress while it builds), so the terminal is never silent.
# Stage 6 (scripts/test-pool.py) builds every test target, then runs every test executable, the
# doc tests and pytest as many at a time as there are CPUs, the slowest first, each exactly as
# `cargo test` runs it: cargo alone runs them one after another, with a core idle under each
# single-test executable. Each job's output is printed whole when it ends, with a line naming it.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stage() { echo "test.sh [$1/7] $2 ($((SECONDS - start)) s)" >&2; }
stage 1 "system packages (apt, only what is missing)"
scripts/ensure-system.sh
stage 2 "the venv and the Python package (silent when both are up to date)"
py=$(scripts/ensure-venv.sh)
stage 3 "cargo fmt --check"
cargo fmt --check
stage 4 "cargo clippy (builds the release profile's lints of every target)"
cargo clippy --release --all-targets -- -D warnings
stage 5 "cargo doc (no broken link in the API docs)"
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet
stage 6 "the tests: every Rust test executable (cargo test --release), the doc tests and pytest, a pool of them at a time"
"$py" scripts/test-pool.py "$py"
stage 7 "the docs site (mkdocs --strict)"
scripts/docs-site.sh
echo "test.sh: all stages passed in $((SECONDS - start)) s" >&2
