#!/usr/bin/env bash
# The kill walk (issue 33): each writer is killed (SIGKILL or SIGTERM, alternately) at N
# spread-out moments of its work, and after every kill
#   - no final name holds a corrupt file (every *.h5 under the output opens through
#     `compare-summaries` against itself, which checks every dataset's checksum and the
#     attribute digests), and
#   - the command run again (`--resume` for experiments, a fresh run otherwise, after a merge's
#     folder is restored) finishes and its output equals the reference of an uninterrupted run
#     (validate: after every fifth kill, its rerun taking a minute).
# Writers: run, experiment, merge, validate --quick --out, protocol --out, and Python's
# spikenav.experiment (the venv's python, or $PYTHON). Slow (minutes); not part of the suite.
# Uses this tree's release binary (or $SPIKENAV).
#   scripts/kill-walk.sh [N]        (N kills per writer, default 10)
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-10}
# SPIKENAV=path/to/spikenav to walk a binary already built (e.g. while the suite builds).
if [ -n "${SPIKENAV:-}" ]; then bin=$SPIKENAV; else cargo build --release --quiet; bin=$PWD/target/release/spikenav; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0

# Every *.h5 final name below $1 is whole (checksums, attribute digests).
whole() {
  local f
  while IFS= read -r -d '' f; do
    if ! "$bin" compare-summaries "$f" "$f" >/dev/null 2>&1; then echo "CORRUPT final name: $f"; fail=1; fi
  done < <(find "$1" -name '*.h5' -print0 2>/dev/null)
}

# Two files hold the same data (provenance aside).
same() {
  if ! "$bin" compare-summaries --ignore-provenance "$1" "$2" >/dev/null 2>&1; then
    echo "DIFFERENT: $2 vs reference $1"; fail=1
  fi
}

# Start "$@" in the background, kill it after $delay seconds with signal $sig, wait for it.
kill_after() {
  local delay=$1 sig=$2; shift 2
  "$@" >/dev/null 2>&1 &
  local pid=$!
  sleep "$delay"
  kill -s "$sig" "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

# Delay of kill k of n over a span of $1 seconds (from 5 % to 95 % of it).
delay_of() { awk -v k="$1" -v n="$n" -v span="$2" 'BEGIN { printf "%.3f", span * (0.05 + 0.9 * k / n) }'; }
signal_of() { if (( $1 % 2 )); then echo TERM; else echo KILL; fi; }

# Wall time of one uninterrupted command, in seconds.
timed() { local t0; t0=$(date +%s.%N); "$@" >/dev/null 2>&1; awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }'; }

model=models/spiking.toml
exp=experiments/fig2.toml
proto=protocols/window.toml

echo "== run ($n kills)"
span=$(timed "$bin" run $model --trials 6 --out "$work/run_ref.h5")
for k in $(seq 0 $((n - 1))); do
  out="$work/run_$k.h5"
  kill_after "$(delay_of "$k" "$span")" "$(signal_of "$k")" "$bin" run $model --trials 6 --out "$out"
  whole "$work"
  "$bin" run $model --trials 6 --out "$out" --force >/dev/null 2>&1 || { echo "rerun failed: $out"; fail=1; }
  same "$work/run_ref.h5" "$out"
done

echo "== experiment ($n kills, each resumed)"
args=(experiment $exp --seeds 2 --trials 8 --jobs 2)
span=$(timed "$bin" "${args[@]}" --out "$work/exp_ref")
for k in $(seq 0 $((n - 1))); do
  out="$work/exp_$k"
  kill_after "$(delay_of "$k" "$span")" "$(signal_of "$k")" "$bin" "${args[@]}" --out "$out"
  whole "$out"
  "$bin" "${args[@]}" --out "$out" --resume >/dev/null 2>&1 || { echo "resume failed: $out"; fail=1; }
  same "$work/exp_ref/summary.h5" "$out/summary.h5"
done

echo "== merge ($n kills)"
span=$(timed "$bin" merge "$work/exp_ref")
for k in $(seq 0 $((n - 1))); do
  out="$work/merge_$k"
  cp -a "$work/exp_ref" "$out" && rm -f "$out/summary.h5"
  kill_after "$(delay_of "$k" "$span")" "$(signal_of "$k")" "$bin" merge "$out"
  whole "$out"
  "$bin" merge "$out" >/dev/null 2>&1 || { echo "merge failed: $out"; fail=1; }
  same "$work/exp_ref/summary.h5" "$out/summary.h5"
done

echo "== validate --quick --out ($n kills)"
span=$(timed "$bin" validate --quick --out "$work/val_ref.h5")
for k in $(seq 0 $((n - 1))); do
  out="$work/val_$k.h5"
  kill_after "$(delay_of "$k" "$span")" "$(signal_of "$k")" "$bin" validate --quick --out "$out"
  whole "$work"
  # A rerun takes the whole validation (a minute): after every fifth kill, into the killed name.
  if (( k % 5 == 4 )); then
    "$bin" validate --quick --out "$out" --force >/dev/null 2>&1 || { echo "rerun failed: $out"; fail=1; }
    same "$work/val_ref.h5" "$out"
  fi
done

echo "== protocol --out ($n kills)"
span=$(timed "$bin" protocol $proto --out "$work/proto_ref.h5")
for k in $(seq 0 $((n - 1))); do
  out="$work/proto_$k.h5"
  kill_after "$(delay_of "$k" "$span")" "$(signal_of "$k")" "$bin" protocol $proto --out "$out"
  whole "$work"
  "$bin" protocol $proto --out "$out" --force >/dev/null 2>&1 || { echo "rerun failed: $out"; fail=1; }
  same "$work/proto_ref.h5" "$out"
done

echo "== Python spikenav.experiment ($n kills: Ctrl-C, SIGTERM, SIGKILL in turn; each resumed)"
py=${PYTHON:-$PWD/.venv/bin/python}
# The Python call into folder $1, with extra arguments $2. A background job starts with SIGINT
# ignored, so the call first puts back Python's own Ctrl-C handler (what a terminal gives it).
pycode() { echo "import signal, spikenav; signal.signal(signal.SIGINT, signal.default_int_handler); spikenav.experiment('fig2', out='$1', seeds=2, trials=8, jobs=2, progress=False$2)"; }
span=$(timed "$py" -c "$(pycode "$work/pyexp_ref" "")")
for k in $(seq 0 $((n - 1))); do
  out="$work/pyexp_$k"
  case $((k % 3)) in 0) sig=INT ;; 1) sig=TERM ;; *) sig=KILL ;; esac
  kill_after "$(delay_of "$k" "$span")" "$sig" "$py" -c "$(pycode "$out" "")"
  whole "$out"
  "$py" -c "$(pycode "$out" ", resume=True")" >/dev/null 2>&1 || { echo "Python resume failed: $out"; fail=1; }
  same "$work/pyexp_ref/summary.h5" "$out/summary.h5"
done
same "$work/exp_ref/summary.h5" "$work/pyexp_ref/summary.h5"

if (( fail )); then echo "kill walk: FAILED"; exit 1; fi
echo "kill walk: $((6 * n)) kills, no corrupt final name, every rerun equal to its reference"
