#!/usr/bin/env bash
# Create .venv (python3 -m venv) and install analysis/requirements.txt into it when the venv is
# missing or the requirements changed since the last install (stamp file .venv/.requirements).
# Prints the venv's python path on stdout; everything else goes to stderr, only on failure.
# PYTHON overrides the interpreter used to create the venv (default: the first Python ≥ 3.13
# found — python3.13 on PATH or pyenv's 3.13 — because brian2 2.11.0, the peer simulator of
# tests/brian2_izhikevich.rs, needs it; else python3). A venv made with an older interpreter
# than the chosen one is rebuilt.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv="$root/.venv"
req="$root/analysis/requirements.txt"
stamp="$venv/.requirements"
py="$venv/bin/python"

if [ -x "$py" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
    echo "$py"
    exit 0
fi

# Serialise concurrent callers (e.g. parallel cargo tests).
exec 9>"$root/.venv.lock"
flock 9
if [ -x "$py" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
    echo "$py"
    exit 0
fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT
fail() { cat "$log" >&2; echo "ensure-venv: $1" >&2; exit 1; }
want=${PYTHON:-}
if [ -z "$want" ]; then
    for cand in python3.13 "$(pyenv root 2>/dev/null || echo "$HOME/.pyenv")"/versions/3.13*/bin/python3; do
        if "$cand" -c "import sys; assert sys.version_info >= (3, 13)" >/dev/null 2>&1; then want=$cand; break; fi
    done
fi
want=${want:-python3}
version() { "$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])'; }
if [ -x "$py" ] && [ "$(version "$py")" != "$(version "$want")" ]; then
    rm -rf "$venv"
fi
if [ ! -x "$py" ]; then
    "$want" -m venv "$venv" >"$log" 2>&1 || fail "creating $venv with $want failed"
fi
"$py" -m pip install -q --disable-pip-version-check -r "$req" >"$log" 2>&1 || fail "installing $req failed"
cp "$req" "$stamp"
echo "$py"
