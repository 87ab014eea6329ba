#!/usr/bin/env bash
# The headline experiment: both models, 20 seeds × 50 trials (experiments/fig2.toml), then the
# paper's Fig. 2 drawn from the run files. Installs what is missing first (scripts/ensure-venv.sh
# prints a line per stage and the build's own progress): the venv, and the Python package whose
# wheel also installs the `spikenav` command (.venv/bin/spikenav) from the same compiled core,
# so the core is built once. Resumable: run it again after an interruption and it only does the
# runs that are missing.
# A line per stage on stderr ("fig2.sh [k/4] …", with the time since the start).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stage() { echo "fig2.sh [$1/4] $2 ($((SECONDS - start)) s)" >&2; }
stage 1 "system packages (apt, only what is missing)"
scripts/ensure-system.sh
stage 2 "the venv and the Python package with its spikenav command (silent when up to date)"
py="$(scripts/ensure-venv.sh)"
spikenav="$(dirname "$py")/spikenav"
out="${1:-results/fig2}"
resume=()
[ -e "$out/experiment.toml" ] && resume=(--resume)
stage 3 "the experiment experiments/fig2.toml into $out"
"$spikenav" experiment experiments/fig2.toml --out "$out" --jobs "$(nproc)" "${resume[@]}"
stage 4 "drawing Fig. 2"
"$py" analysis/fig2.py "$out" -o "$out/fig2.png" --map-trial 10
echo "Fig. 2: $out/fig2.png"
