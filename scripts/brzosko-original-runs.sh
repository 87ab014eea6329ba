#!/usr/bin/env bash
# Many simulations of the original Brzosko et al. 2017 code in GNU Octave, for the
# distributional comparison (docs/brzosko2017.md): for seed = SEED0 … SEED0+N−1, one 40-trial
# simulation with ACh on (ACH=1) or off (ACH=0), its per-trial CSV written to
# OUT/ach$ACH/seed$SEED.csv and a line "seed,cpu_s,wall_s" (Octave's user + system CPU and wall
# time) appended to OUT/ach$ACH/cpu.csv. Seeds already done are skipped, so the script resumes.
# A failed simulation leaves no CSV; Octave's messages of the last one are in OUT/ach$ACH/last.log.
# Usage: scripts/brzosko-original-runs.sh ORIG_DIR OUT ACH SEED0 N
set -euo pipefail
orig=$1 out=$2 ach=$3 seed0=$4 n=$5
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mkdir -p "$out/ach$ach"
[ -f "$out/ach$ach/cpu.csv" ] || echo "seed,cpu_s,wall_s" >"$out/ach$ach/cpu.csv"
for ((s = seed0; s < seed0 + n; s++)); do
    csv="$out/ach$ach/seed$s.csv"
    [ -f "$csv" ] && continue
    tmp=$(mktemp -d)
    "$here/brzosko-reference.py" "$orig" "$tmp" --seed "$s" --ach "$ach" >"$out/ach$ach/last.log" 2>&1 || true
    if [ -f "$tmp/summary.csv" ] && [ "$(wc -l <"$tmp/summary.csv")" -eq 41 ]; then
        mv "$tmp/summary.csv" "$csv"
        echo "$s,$(tr ' ' , <"$tmp/cpu.txt")" >>"$out/ach$ach/cpu.csv"
    fi
    rm -rf "$tmp"
done
