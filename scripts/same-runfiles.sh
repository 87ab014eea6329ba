#!/usr/bin/env bash
# Behaviour unchanged? Build git revision REV (default: main) in a scratch worktree, run the same
# work with it and with this tree's release binary, and compare the outputs dataset by dataset
# (`spikenav compare-summaries`; every attribute too, except the root `model` text, which gains
# new keys when parameters are added, the summary's `experiment` text, which embeds the model
# texts, the provenance `spikenav_version` and `git_revision`, which name the revisions, and
# `attribute_digests`, which digests `git_revision` along with every other attribute, each of
# which is compared on its own).
# Each binary reads the model and experiment files of its own revision. NEW (default below)
# names what main writes since 92ecab4 and older revisions did not: the `git_revision`
# attribute, the datasets' `units` / `description` / `dimensions` and the `/cells` group. They
# are left out only where REV's file lacks them (`compare-summaries --ignore-where-a-lacks`):
# against an older REV they are passed over; between two revisions of main that write them
# (any since 92ecab4) they are all compared, and one this tree stopped writing is a
# difference. Compared:
#   - run files of the 2003 model (with --shadow, spikes, the dopamine and trace variants) and of
#     Brzosko et al. 2017 (+ACh with spikes, −ACh);
#   - an experiment (fig2, 2 seeds × 12 trials): its summary.h5 and every run file it wrote;
#   - the validation output (`validate --quick --out`).
#   scripts/same-runfiles.sh [REV]
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:-main}
NEW=${NEW-git_revision,units,description,dimensions,cells,attribute_digests}
scratch=$(mktemp -d)
trap 'git worktree remove --force "$scratch/tree" >/dev/null 2>&1 || true; rm -rf "$scratch"' EXIT
git worktree add --detach "$scratch/tree" "$rev" >/dev/null
cargo build --release --quiet
# Seeded with this tree's build, so that only spikenav itself is compiled again for REV.
mkdir -p "$scratch/target" && cp -a target/release "$scratch/target/"
(cd "$scratch/tree" && CARGO_TARGET_DIR="$PWD/../target" cargo build --release --quiet)
old="$scratch/target/release/spikenav" new="$PWD/target/release/spikenav"
status=0

# Compare two files; print "same: LABEL" or the differences.
same() {
  local label=$1 a=$2 b=$3 diffs
  if [ ! -f "$a" ] || [ ! -f "$b" ]; then echo "MISSING: $label ($a or $b)"; status=1; return; fi
  diffs=$("$new" compare-summaries ${NEW:+--ignore-where-a-lacks "$NEW"} "$a" "$b" 2>&1 \
    | grep -v -e '^/@model' -e '^/@experiment' -e '^/@spikenav_version' -e '^/@git_revision' \
      -e '^/@attribute_digests' -e '^error: ' \
      -e 'hold identical' || true)
  if [ -n "$diffs" ]; then echo "DIFFERENT: $label"; echo "$diffs"; status=1; else echo "same: $label"; fi
}

runs=(
  "models/spiking.toml --seed 3 --trials 6 --shadow --record-spikes 1"
  "models/spiking.toml --seed 4 --trials 4 --set spiking.dopamine=decaying --set spiking.a_minus=0.3"
  "models/spiking.toml --seed 5 --trials 4 --set spiking.a_minus=0.3"
  "models/spiking.toml --seed 6 --trials 3 --set learning.tau_c_ms=0"
  "models/spiking.toml --seed 7 --trials 2 --record-synapses strongest:4,field"
  "models/spiking.toml --seed 8 --trials 3 --shadow --set spiking.tag_kernel=rise_decay"
  "models/rate.toml --seed 3 --trials 6"
  "models/brzosko2017.toml --seed 3 --trials 3 --record-spikes 1,3"
  "models/brzosko2017.toml --seed 4 --trials 2 --set brzosko.plasticity.ach=false"
)
for k in "${!runs[@]}"; do
  # Each binary with its own revision's model files (a new key is unknown to the old one).
  # shellcheck disable=SC2086
  (cd "$scratch/tree" && "$old" run ${runs[$k]} --out "$scratch/old$k.h5" >/dev/null)
  # shellcheck disable=SC2086
  "$new" run ${runs[$k]} --out "$scratch/new$k.h5" >/dev/null
  same "run ${runs[$k]}" "$scratch/old$k.h5" "$scratch/new$k.h5"
done

experiment="experiments/fig2.toml --seeds 2 --trials 12 --jobs 2"
# shellcheck disable=SC2086
(cd "$scratch/tree" && "$old" experiment $experiment --out "$scratch/old_exp" >/dev/null)
# shellcheck disable=SC2086
"$new" experiment $experiment --out "$scratch/new_exp" >/dev/null
same "experiment $experiment: summary.h5" "$scratch/old_exp/summary.h5" "$scratch/new_exp/summary.h5"
n_runs=0
for f in "$scratch"/old_exp/runs/*.h5; do
  same "experiment run $(basename "$f")" "$f" "$scratch/new_exp/runs/$(basename "$f")"
  n_runs=$((n_runs + 1))
done
[ "$(find "$scratch/new_exp/runs" -name '*.h5' | wc -l)" -eq "$n_runs" ] || { echo "DIFFERENT: number of experiment runs"; status=1; }

# The validation exits non-zero when a figure fails; its file is written either way.
(cd "$scratch/tree" && "$old" validate --quick --out "$scratch/old_validation.h5" >/dev/null 2>&1) || true
"$new" validate --quick --out "$scratch/new_validation.h5" >/dev/null 2>&1 || true
same "validate --quick --out" "$scratch/old_validation.h5" "$scratch/new_validation.h5"
exit $status
