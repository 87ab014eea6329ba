#!/usr/bin/env bash
# The whole test suite, on a fresh Debian machine with the Rust toolchain: installs what is
# missing (libhdf5-dev and pkg-config via apt, the analysis venv via pip and the Python package
# `spikenav` built into it with maturin; the SLURM test installs slurm-wlm and munge itself),
# then runs formatting, lints, the API docs (no broken link) and every test in release mode (the statistical and learning
# tests need optimised code), then the Python package's tests and the quick-start notebook
# (pytest, python/tests), and the docs site (scripts/docs-site.sh: mkdocs --strict, the Python
# API reference from the docstrings).
# A line per stage on stderr ("test.sh [k/8] …", with the time since the start), then that
# stage's own output (cargo's progress while it builds), so the terminal is never silent.
# Stage 6 builds every test target, then runs tests/mutation_walk.rs (the slowest binary: it
# runs the command line on every mutated leaf of the shipped files, two cases at a time) beside
# all the others, which cargo would otherwise run one binary after another with a core idle
# under each single-test binary; the walk's lines are prefixed "mutation_walk | ". Stages 7 and 8
# run while the walk finishes; the script waits for it and fails if either half failed.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stage() { echo "test.sh [$1/8] $2 ($((SECONDS - start)) s)" >&2; }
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
stage 6 "cargo test --release (builds the tests, then runs them: tests/mutation_walk.rs beside the others)"
cargo test --release --no-run
# Every test target but the walk, as cargo finds them (tests/*.rs, tests/*/main.rs), so that a
# new test file is never left out.
others=()
for f in tests/*.rs tests/*/main.rs; do
    [ -e "$f" ] || continue
    name=$(basename "$f" .rs)
    [ "$name" = main ] && name=$(basename "$(dirname "$f")")
    [ "$name" = mutation_walk ] || others+=(--test "$name")
done
# The walk in a session of its own (setsid), so that it can be stopped as a whole (cargo, the
# test binary and the commands it runs) if this script ends early or is interrupted.
setsid -w bash -c 'set -o pipefail
    cargo test --release --test mutation_walk -- --include-ignored --nocapture 2>&1 | sed -u "s/^/mutation_walk | /"' >&2 &
walk=$!
stop_walk() { kill -TERM -- -"$walk" 2>/dev/null || true; }
trap stop_walk EXIT
trap 'stop_walk; exit 130' INT TERM
ok=1
cargo test --release --lib --bins "${others[@]}" -- --include-ignored || ok=0
[ "$ok" = 1 ] && { cargo test --release --doc || ok=0; }
beside() { kill -0 "$walk" 2>/dev/null && echo ", beside tests/mutation_walk.rs" || true; }
if [ "$ok" = 1 ]; then
    stage 7 "pytest (python/tests$(beside))"
    "$py" -m pytest -q || ok=0
fi
if [ "$ok" = 1 ]; then
    stage 8 "the docs site (mkdocs --strict$(beside))"
    scripts/docs-site.sh || ok=0
fi
if kill -0 "$walk" 2>/dev/null; then
    echo "test.sh [6/8] waiting for tests/mutation_walk.rs ($((SECONDS - start)) s)" >&2
fi
walk_ok=1
wait "$walk" || walk_ok=0
trap - EXIT INT TERM
if [ "$walk_ok" = 0 ]; then
    echo "test.sh: tests/mutation_walk.rs failed (its lines above, prefixed \"mutation_walk | \")" >&2
fi
if [ "$ok" = 0 ]; then
    echo "test.sh: a stage failed (see above)" >&2
fi
[ "$ok" = 1 ] && [ "$walk_ok" = 1 ] || exit 1
echo "test.sh: all stages passed in $((SECONDS - start)) s" >&2
