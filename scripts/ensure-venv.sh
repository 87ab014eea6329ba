#!/usr/bin/env bash
# Create .venv (python3 -m venv) and install analysis/requirements.txt into it when the venv is
# missing or the requirements changed since the last install (stamp file .venv/.requirements);
# then build the Python package `spikenav` (pyproject.toml, bindings/python) with maturin into
# target/wheels (the release profile of target/, so the core's release build is reused) and
# install it when it is missing or older than its sources (stamp file .venv/.package).
# Inside `cargo test` (CARGO_MANIFEST_DIR set) the package is never built, because cargo holds
# target/ while tests run: a stale package is used as it is, a missing one is an error that
# says to run this script (or scripts/test.sh, which runs it first).
# Prints the venv's python path on stdout. On stderr: nothing when everything is in place; else
# one line per stage (creating the venv, installing the requirements, building the package)
# followed by pip's, cargo's and maturin's own progress, so a first build is never silent.
# PYTHON overrides the interpreter used to create the venv (default python3).
# `ensure-venv.sh bench` does the same for the peer simulators: .venv-bench from
# benchmarks/requirements.txt (kept apart: the test suite does not need them).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ "${1:-}" = bench ]; then
    venv="$root/.venv-bench"
    req="$root/benchmarks/requirements.txt"
else
    venv="$root/.venv"
    req="$root/analysis/requirements.txt"
fi
stamp="$venv/.requirements"
pkg_stamp="$venv/.package"
py="$venv/bin/python"

requirements_ok() { [ -x "$py" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; }
# The package's sources: the core crate, the bindings, the Python layer, the build files and
# the model, experiment and protocol files it ships.
package_ok() {
    [ "${1:-}" = bench ] && return 0
    [ -f "$pkg_stamp" ] || return 1
    # The package ships models/, experiments/ and protocols/ (python/spikenav/data links to them).
    [ -z "$(cd "$root" && find src bindings python pyproject.toml Cargo.toml Cargo.lock models experiments \
        protocols -newer "$pkg_stamp" \( -type f -o -type l \) -not -path '*/__pycache__/*' -not -path 'python/tests/*' \
        -print -quit)" ]
}
if requirements_ok && package_ok "${1:-}"; then
    echo "$py"
    exit 0
fi

# Serialise concurrent callers (e.g. parallel cargo tests).
exec 9>"$venv.lock"
flock 9
if requirements_ok && package_ok "${1:-}"; then
    echo "$py"
    exit 0
fi

say() { echo "ensure-venv: $*" >&2; }
fail() { echo "ensure-venv: $1" >&2; exit 1; }
if ! requirements_ok; then
    if [ ! -x "$py" ]; then
        say "creating the venv $venv"
        "${PYTHON:-python3}" -m venv "$venv" >&2 || fail "creating $venv failed"
    fi
    say "installing ${req#"$root"/} into it (pip; a few minutes the first time)"
    # pip's lines but the per-file noise; pipefail makes pip's failure the pipeline's.
    "$py" -m pip install --disable-pip-version-check --progress-bar off -r "$req" 2>&1 \
        | { grep -v -E '^(Requirement already satisfied|  Using cached|  Downloading|  Obtaining)' || true; } >&2 \
        || fail "installing $req failed"
    cp "$req" "$stamp"
fi
if ! package_ok "${1:-}"; then
    if [ -n "${CARGO_MANIFEST_DIR:-}" ]; then
        # Under cargo test: building would wait for target/, which cargo holds until the tests end.
        [ -f "$pkg_stamp" ] || { echo "ensure-venv: the Python package spikenav is not installed in $venv;" \
            "run scripts/ensure-venv.sh (or scripts/test.sh) before cargo test" >&2; exit 1; }
    else
        touch "$pkg_stamp.new"  # sources edited during the build make the next call build again
        say "building the Python package spikenav and its spikenav command (maturin + cargo, release profile;" \
            "about 5 min on 2 cores from nothing, seconds when only Python files changed)"
        (cd "$root" && "$py" -m maturin build --release -o target/wheels) >&2 \
            || fail "building the Python package (maturin build) failed"
        wheel=$(ls -t "$root"/target/wheels/spikenav-*.whl | head -n 1)
        say "installing ${wheel#"$root"/}"
        "$py" -m pip install -q --disable-pip-version-check --no-deps --force-reinstall "$wheel" >&2 \
            || fail "installing $wheel failed"
        mv "$pkg_stamp.new" "$pkg_stamp"
    fi
fi
echo "$py"
