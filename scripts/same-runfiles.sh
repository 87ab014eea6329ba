#!/usr/bin/env bash
# Behaviour unchanged? Build git revision REV (default: main) in a scratch worktree, run the same
# models with it and with this tree's release binary, and compare the run files dataset by
# dataset (`spikenav compare-summaries`; every attribute too, except the root `model` text,
# which gains new keys when parameters are added, and `spikenav_version`). Each binary reads
# the model files of its own revision.
#   scripts/same-runfiles.sh [REV]
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:-main}
scratch=$(mktemp -d)
trap 'git worktree remove --force "$scratch/tree" >/dev/null 2>&1 || true; rm -rf "$scratch"' EXIT
git worktree add --detach "$scratch/tree" "$rev" >/dev/null
cargo build --release --quiet
(cd "$scratch/tree" && CARGO_TARGET_DIR="$PWD/../target" cargo build --release --quiet)
old="$scratch/target/release/spikenav" new=target/release/spikenav
runs=(
  "models/spiking.toml --seed 3 --trials 6 --shadow --record-spikes 1"
  "models/spiking.toml --seed 4 --trials 4 --set spiking.dopamine=decaying --set spiking.a_minus=0.3"
  "models/spiking.toml --seed 5 --trials 4 --set spiking.a_minus=0.3"
  "models/spiking.toml --seed 6 --trials 3 --set learning.tau_c_ms=0"
  "models/rate.toml --seed 3 --trials 6"
)
status=0
for k in "${!runs[@]}"; do
  # Each binary with its own revision's model files (a new key is unknown to the old one).
  # shellcheck disable=SC2086
  (cd "$scratch/tree" && "$old" run ${runs[$k]} --out "$scratch/old$k.h5" >/dev/null)
  # shellcheck disable=SC2086
  "$new" run ${runs[$k]} --out "$scratch/new$k.h5" >/dev/null
  diffs=$("$new" compare-summaries "$scratch/old$k.h5" "$scratch/new$k.h5" 2>&1 | grep -v -e '^/@model' -e '^/@spikenav_version' -e '^error: ' -e 'hold identical' || true)
  if [ -n "$diffs" ]; then echo "DIFFERENT: ${runs[$k]}"; echo "$diffs"; status=1; else echo "same: ${runs[$k]}"; fi
done
exit $status
