#!/usr/bin/env bash
# The whole test suite, on a fresh Debian machine with the Rust toolchain: installs what is
# missing (libhdf5-dev and pkg-config via apt, the analysis venv via pip and the Python package
# `spikenav` built into it with maturin; the SLURM test installs slurm-wlm and munge itself),
# then runs formatting, lints, the API docs (no broken link) and every test in release mode (the statistical and learning
# tests need optimised code), then the Python package's tests and the quick-start notebook
# (pytest, python/tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/ensure-system.sh
py=$(scripts/ensure-venv.sh)
cargo fmt --check
cargo clippy --release --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet  # no broken link in the API docs
cargo test --release -- --include-ignored
"$py" -m pytest -q
