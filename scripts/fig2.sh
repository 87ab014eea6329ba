#!/usr/bin/env bash
# The headline experiment: both models, 20 seeds × 50 trials (experiments/fig2.toml), then the
# paper's Fig. 2 drawn from the run files. Installs what is missing first, and the spikenav
# command itself. Resumable: run it
# again after an interruption and it only does the runs that are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/ensure-system.sh
py="$(scripts/ensure-venv.sh)"
# The spikenav command on PATH (~/.cargo/bin), built in target/ so nothing compiles twice.
cargo install --path . --locked --target-dir target --quiet
spikenav="${CARGO_HOME:-$HOME/.cargo}/bin/spikenav"
out="${1:-results/fig2}"
resume=()
[ -e "$out/experiment.toml" ] && resume=(--resume)
"$spikenav" experiment experiments/fig2.toml --out "$out" --jobs "$(nproc)" "${resume[@]}"
"$py" analysis/fig2.py "$out" -o "$out/fig2.png" --map-trial 10
echo "Fig. 2: $out/fig2.png"
