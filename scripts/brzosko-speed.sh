#!/usr/bin/env bash
# Speed side by side (docs/brzosko2017.md, "Speed"): the original Brzosko et al. 2017 code in
# GNU Octave (headless, scripts/brzosko-reference.py; seed 1, +ACh, its first TRIALS trials,
# default 40) and spikenav on the same core (taskset -c CORE, default 1), in one script run so
# that both see the same load: spikenav runs SEEDS simulations (default 10) of 40 trials, each
# a full `spikenav run` writing its run file (positions every ms), and then the same with
# positions off. Prints wall and CPU (user + sys) seconds, simulated seconds and the ratios per
# simulated second (the two simulate different random trajectories, so the fair unit is CPU
# per simulated second; per 40-trial simulation as well when TRIALS = 40).
# SPIKENAV_BIN names a built binary to use instead of building this tree's.
# Usage: scripts/brzosko-speed.sh ORIG_DIR [CORE] [SEEDS] [TRIALS]
set -euo pipefail
orig=$1 core=${2:-1} seeds=${3:-10} trials=${4:-40}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
bin=${SPIKENAV_BIN:-}
if [ -z "$bin" ]; then
    cargo build --release --quiet
    bin=$root/target/release/spikenav
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
TIMEFORMAT='%R %U %S'
t_oct=$( { time taskset -c "$core" scripts/brzosko-reference.py "$orig" "$tmp/oct" --seed 1 --ach 1 --last-trial "$trials" >/dev/null 2>&1; } 2>&1 )
sim_oct=$(awk -F, 'NR > 1 { s += $5 } END { print s / 1000 }' "$tmp/oct/summary.csv")
t_sn=$( { time for s in $(seq 1 "$seeds"); do taskset -c "$core" "$bin" run models/brzosko2017.toml --trials 40 --seed "$s" --out "$tmp/sn$s.h5" >/dev/null; done; } 2>&1 )
t_lean=$( { time for s in $(seq 1 "$seeds"); do taskset -c "$core" "$bin" run models/brzosko2017.toml --trials 40 --seed "$s" --set brzosko.recording.position_every_ms=0 --out "$tmp/lean$s.h5" >/dev/null; done; } 2>&1 )
sim_sn=NaN
if [ -x .venv/bin/python ]; then
    sim_sn=$(.venv/bin/python -c "
import h5py, sys
print(sum(h5py.File(f, 'r')['trials/duration_ms'][:].sum() for f in sys.argv[1:]) / 1000)" "$tmp"/sn*.h5)
fi
python3 - "$t_oct" "$sim_oct" "$t_sn" "$t_lean" "$sim_sn" "$seeds" "$trials" <<'PY'
import sys
(ow, ou, os_), sim_o = map(float, sys.argv[1].split()), float(sys.argv[2])
(sw, su, ss), (lw, lu, ls) = map(float, sys.argv[3].split()), map(float, sys.argv[4].split())
sim_s, n = float(sys.argv[5]), int(sys.argv[6])
print(f"original (Octave), trials 1-{int(sys.argv[7])} of one simulation: wall {ow:.1f} s, CPU {ou + os_:.1f} s, simulated {sim_o:.1f} s")
print(f"spikenav, {n} simulations of 40 trials (run files, positions every ms): wall {sw:.2f} s, CPU {su + ss:.2f} s, simulated {sim_s:.1f} s")
print(f"spikenav, the same without positions: wall {lw:.2f} s, CPU {lu + ls:.2f} s")
per_o, per_s, per_l = (ou + os_), (su + ss) / n, (lu + ls) / n
if int(sys.argv[7]) == 40:
    print(f"CPU per simulation: original {per_o:.1f} s, spikenav {per_s:.3f} s ({per_o / per_s:.0f}x), without positions {per_l:.3f} s ({per_o / per_l:.0f}x)")
if sim_s == sim_s:
    print(f"CPU per simulated second: original {per_o / sim_o:.3f} s, spikenav {(su + ss) / sim_s:.5f} s ({(per_o / sim_o) / ((su + ss) / sim_s):.0f}x), without positions {(lu + ls) / sim_s:.5f} s ({(per_o / sim_o) / ((lu + ls) / sim_s):.0f}x)")
PY
