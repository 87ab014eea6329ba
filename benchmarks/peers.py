"""Run docs/model.md §7's workload on spikenav and its peers in one go and compare them.

    scripts/ensure-venv.sh bench     # .venv-bench: brian2, nest-simulator (once)
    cargo build --release
    .venv-bench/bin/python benchmarks/peers.py [--seconds 20] [--readme README.md] [--json out.json]

Runs, one after the other on one core each: `spikenav bench --json` (median of 21), Brian2
runtime (Cython), Brian2 cpp_standalone and NEST 3 (`brian2_bench.py`, `nest_bench.py`, the
same network from `workload.py`). Prints a table: simulated seconds per wall second, how many
times faster spikenav is, and the operating point of each (PC and AC spikes and synaptic
events per simulated second: the same work). `--readme` replaces the text between the markers
`<!-- peers:begin -->` and `<!-- peers:end -->` with the table.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HERE = Path(__file__).resolve().parent
BEGIN, END = "<!-- peers:begin -->", "<!-- peers:end -->"


def run_json(cmd: list[str]) -> dict:
    env = dict(os.environ, PYNEST_QUIET="1", OMP_NUM_THREADS="1")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    if p.returncode != 0:
        raise SystemExit(f"error: {' '.join(cmd)} failed:\n{p.stderr[-3000:]}")
    lines = [line for line in p.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise SystemExit(f"error: {' '.join(cmd)} printed no JSON:\n{p.stdout[-2000:]}")
    return json.loads(lines[-1])


def num(x: float) -> str:
    return f"{x:.0f}" if x >= 100 else f"{x:.3g}"


def table(rows: list[dict], ref: dict) -> str:
    out = ["| simulator | sim s per wall s | spikenav is … × faster | PC spikes / sim s | AC spikes / sim s (AC rate) "
           "| synaptic events / sim s | synaptic events / wall s |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = ref["realtime_factor"] / r["realtime_factor"]
        out.append(f"| {r['simulator']} | {num(r['realtime_factor'])} | {'—' if r is ref else num(ratio)} "
                   f"| {r['pc_spikes_per_sim_s']:.0f} | {r['ac_spikes_per_sim_s']:.0f} ({r['ac_rate_hz']:.1f} Hz) "
                   f"| {r['synaptic_events_per_sim_s'] / 1e6:.2f} M | {num(r['synaptic_events_per_s'] / 1e6)} M |")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--spikenav", default=str(ROOT / "target" / "release" / "spikenav"))
    ap.add_argument("--readme", help="write the table into this file between the peers markers")
    ap.add_argument("--json", help="write all results to this file")
    a = ap.parse_args()
    py = sys.executable
    secs = ["--seconds", str(a.seconds)]
    runs = [
        # A 20 s workload takes spikenav ~20 ms: many repeats, the median, the range shown.
        ("spikenav", [a.spikenav, "bench", "--json", "--repeat", "21", *secs]),
        ("brian2 runtime", [py, str(HERE / "brian2_bench.py"), "--device", "runtime", *secs]),
        ("brian2 cpp_standalone", [py, str(HERE / "brian2_bench.py"), "--device", "cpp_standalone", *secs]),
        ("nest", [py, str(HERE / "nest_bench.py"), *secs]),
    ]
    rows = []
    for name, cmd in runs:
        t0 = time.perf_counter()
        r = run_json(cmd)
        r.setdefault("simulator", f"spikenav {subprocess.run([a.spikenav, '--version'], capture_output=True, text=True).stdout.split()[-1]}"
                     f" (median of {r.get('repeats', 1)}: {num(r.get('realtime_factor_min', float('nan')))}–"
                     f"{num(r.get('realtime_factor_max', float('nan')))})")
        print(f"{name}: {num(r['realtime_factor'])}× real time ({time.perf_counter() - t0:.0f} s in all)", file=sys.stderr)
        rows.append(r)
    ref = rows[0]
    for r in rows[1:]:
        if (r["n_pc"], r["n_ac"]) != (ref["n_pc"], ref["n_ac"]):
            raise SystemExit(f"error: {r['simulator']} ran {r['n_pc']} × {r['n_ac']}, spikenav {ref['n_pc']} × {ref['n_ac']}")
    load = os.getloadavg()[0]
    note = (f"Measured by `benchmarks/peers.py --seconds {a.seconds:g}` on {platform.machine()}, "
            f"{os.cpu_count()} cores, one thread each, load average {load:.1f} at the end"
            f"{' (a loaded machine: rerun idle for clean figures)' if load > 1.5 else ''}. "
            f"Wall time is the simulation alone (Brian2's code generation and compilation, NEST's network "
            f"construction excluded: build {rows[1].get('build_s', float('nan')):.0f} s runtime, "
            f"{rows[2].get('build_s', float('nan')):.0f} s standalone).")
    text = table(rows, ref) + "\n\n" + note
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "load_average": load}, indent=1))
    if a.readme:
        p = Path(a.readme)
        s = p.read_text()
        if BEGIN not in s or END not in s:
            raise SystemExit(f"error: {p} has no {BEGIN} … {END} markers")
        head, rest = s.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        p.write_text(f"{head}{BEGIN}\n{text}\n{END}{tail}")
        print(f"wrote the table into {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
