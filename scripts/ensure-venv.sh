#!/usr/bin/env bash
# Create .venv (python3 -m venv) and install analysis/requirements.txt into it when the venv is
# missing or the requirements changed since the last install (stamp file .venv/.requirements).
# Prints the venv's python path on stdout; everything else goes to stderr, only on failure.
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
py="$venv/bin/python"

if [ -x "$py" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
    echo "$py"
    exit 0
fi

# Serialise concurrent callers (e.g. parallel cargo tests).
exec 9>"$venv.lock"
flock 9
if [ -x "$py" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
    echo "$py"
    exit 0
fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT
fail() { cat "$log" >&2; echo "ensure-venv: $1" >&2; exit 1; }
if [ ! -x "$py" ]; then
    "${PYTHON:-python3}" -m venv "$venv" >"$log" 2>&1 || fail "creating $venv failed"
fi
"$py" -m pip install -q --disable-pip-version-check -r "$req" >"$log" 2>&1 || fail "installing $req failed"
cp "$req" "$stamp"
echo "$py"
