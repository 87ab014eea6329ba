#!/usr/bin/env bash
# Run files of two spikenav binaries on the shipped models, compared dataset by dataset
# (`spikenav compare-summaries`: same groups, attributes and values bit for bit). Used to show
# that a change leaves default behaviour bit-identical: build the old revision, copy its binary,
# build the new one, then
#
#   A_MODELS=/tmp/models-before scripts/same-runs.sh /tmp/spikenav-before target/release/spikenav [OUT_DIR] [-- --set k=v ...]
#
# A_MODELS (default models/) is where the first binary reads rate.toml and spiking.toml (an old
# binary refuses keys added since).
# Variants: rate and spiking models (30 trials), spiking with shadow mode, with decaying
# dopamine, with LTD (A_- > 0: the eager, non-deferred synapse path) and with spikes recorded.
# Extra arguments after `--` are passed to every run (e.g. `--set learning.dopamine_delay_ms=0`).
# Exit status 1 if any pair differs.
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1
b=$2
out=${3:-/tmp/spikenav-same-runs}
shift 2
[ $# -gt 0 ] && [ "$1" != "--" ] && shift
[ "${1:-}" = "--" ] && shift
extra=("$@")
mkdir -p "$out/a" "$out/b"
variants=(
  "rate|models/rate.toml|--trials 30"
  "spiking|models/spiking.toml|--trials 30"
  "shadow|models/spiking.toml|--trials 8 --shadow"
  "decaying|models/spiking.toml|--trials 8 --set spiking.dopamine=\"decaying\""
  "ltd|models/spiking.toml|--trials 8 --set spiking.a_minus=0.5"
  "spikes|models/spiking.toml|--trials 3 --record-spikes 1,3"
  "rate_tau5000|models/rate.toml|--trials 10 --set learning.tau_c_ms=5000"
)
status=0
for v in "${variants[@]}"; do
  IFS='|' read -r name model args <<<"$v"
  for side in a b; do
    bin=$b m=$model
    [ "$side" = a ] && bin=$a m=${A_MODELS:-models}/${model#models/}
    eval "\"$bin\" run $m --seed 3 $args --out \"$out/$side/$name.h5\" ${extra[*]:-}" >/dev/null 2>&1
  done
  if "$b" compare-summaries "$out/a/$name.h5" "$out/b/$name.h5" >/dev/null 2>"$out/$name.diff"; then
    echo "$name: identical"
  else
    echo "$name: DIFFERENT"; head -5 "$out/$name.diff"; status=1
  fi
done
exit $status
