"""Export a spikenav run file to NWB (Neurodata Without Borders, the DANDI format) with pynwb.

    python analysis/to_nwb.py RUN.h5 -o RUN.nwb [--inspect]

What goes where:
- `units`: one row per cell of both populations (place cells first, then action cells), with
  the columns `population`, `node_id`, `preferred_direction_rad` (action cells; NaN for place
  cells), `place_field_x_cm` / `place_field_y_cm` (place cells; NaN for action cells) and the
  spike times in seconds. Only the trials whose spikes were recorded have spikes.
- `processing/behavior/Position/position`: the agent's position before each move, a
  `SpatialSeries` (cm, conversion 0.01 to metres), one sample per step at the step's start.
- `processing/behavior/*`: the other per-step series (action, greedy angle, ε, reward, δ, ...).
- `trials`: start and stop (s), `trial`, `latency`, `censored`, `optimal_latency`,
  `wall_hits`, `start_x_cm`, `start_y_cm`.
- Metadata: `session_id` = seed and run index, `experiment_description` = the model's
  description, `notes` = seed, run index and the resolved model TOML, `source_script` =
  spikenav's version. The session start is a fixed date (a simulation has no wall clock).

Times: the spike clock of the run (ms / 1000) for spiking runs; step index × T_cycle for rate
runs. `--inspect` runs nwbinspector on the written file and exits 1 on any critical issue.
"""
from __future__ import annotations

import argparse
import os
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from spikenav import io  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

SESSION_START = datetime(2000, 1, 1, tzinfo=timezone.utc)
STEP_SERIES_UNITS = {"action_rad": "rad", "greedy_rad": "rad", "epsilon": "1", "reward": "1", "delta": "1",
                     "q_taken": "1"}


def build(run: dict):
    from pynwb import NWBFile, TimeSeries
    from pynwb.behavior import Position, SpatialSeries
    from pynwb.file import Subject
    from pynwb.misc import Units

    cfg = run["model"]
    desc = cfg.get("model", {}).get("description", "") or f"spikenav {run['kind']} model"
    nwb = NWBFile(
        session_description=f"spikenav {run['kind']} model: {len(run['trials']['trial'])} trials of the "
                            "Morris water-maze task (Strösslin & Gerstner 2003)",
        identifier=f"spikenav-{run['kind']}-seed{run['seed']}-run{run['run_index']}-{Path(run['path']).stem}",
        session_start_time=SESSION_START,
        session_id=f"seed {run['seed']}, run index {run['run_index']}",
        experiment_description=desc,
        notes=f"seed = {run['seed']}\nrun_index = {run['run_index']}\n\n{run['model_text']}",
        source_script=f"spikenav {run['version']} (analysis/to_nwb.py)",
        source_script_file_name="to_nwb.py",
        keywords=["spikenav", "simulation", "reinforcement learning", "place cells", "STDP"],
        subject=Subject(subject_id=f"spikenav-seed{run['seed']}-run{run['run_index']}", sex="U", age="P0D",
                        description="simulated agent: the Strösslin & Gerstner (2003) navigation model; no species, "
                                    "age 0 = created at the start of the run"),
    )

    # Units: both populations.
    if run.get("spikes"):
        # Action-cell spikes lie on the dt grid; place-cell spike times are exact (finer).
        dt_s = float(cfg.get("spiking", {}).get("dt_ms", float("nan"))) / 1000.0
        nwb.units = Units(name="units", resolution=dt_s, description="place cells (Poisson) and action cells (LIF)")
        nwb.add_unit_column("population", "SONATA population: place_cells or action_cells")
        nwb.add_unit_column("node_id", "node id within the population (SONATA node_ids)")
        nwb.add_unit_column("preferred_direction_rad", "action cell's preferred direction 2πi/N_AC (rad); NaN for place cells")
        nwb.add_unit_column("place_field_x_cm", "place-field centre x (cm); NaN for action cells")
        nwb.add_unit_column("place_field_y_cm", "place-field centre y (cm); NaN for action cells")
        try:
            centres = io.place_field_centres(cfg)
        except io.LayoutError:
            centres = None
        phi = io.preferred_directions(cfg)
        for pop in ("place_cells", "action_cells"):
            t, ids = io.trial_spikes(run, pop)
            order = np.argsort(ids, kind="stable")
            t, ids = t[order], ids[order]
            n = io.population_size(cfg, pop)
            bounds = np.searchsorted(ids, np.arange(n + 1, dtype=np.uint64))
            for k in range(n):
                pc = pop == "place_cells"
                nwb.add_unit(
                    spike_times=t[bounds[k]:bounds[k + 1]] / 1000.0,
                    population=pop,
                    node_id=k,
                    preferred_direction_rad=float("nan") if pc else float(phi[k]),
                    place_field_x_cm=float(centres[k, 0]) if pc and centres is not None else float("nan"),
                    place_field_y_cm=float(centres[k, 1]) if pc and centres is not None else float("nan"),
                )

    # Position and per-step series.
    st = run["steps"]
    start_ms, end_ms = io.step_times_ms(run)
    ts = start_ms / 1000.0
    steps = np.diff(ts)
    regular = len(ts) > 1 and np.allclose(steps, steps[0], rtol=1e-9, atol=0.0)
    # Regular steps (every spiking step is one theta cycle) are stored as a start and a rate.
    clock = {"starting_time": float(ts[0]), "rate": float(1.0 / steps[0])} if regular else {"timestamps": ts}
    behavior = nwb.create_processing_module("behavior", "the agent's path and per-step series (/steps of the run file)")
    pos = Position(name="Position")
    pos.add_spatial_series(SpatialSeries(
        name="position", data=np.asarray(st["position_cm"], float), **clock, unit="meters", conversion=0.01,
        reference_frame="arena corner (0, 0); x, y in cm (conversion 0.01 to metres)",
        description="position before each move, sampled at the start of the step (its evaluation phase)",
    ))
    behavior.add(pos)
    for name, data in sorted(st.items()):
        data = np.asarray(data)
        if name in ("trial", "position_cm") or data.ndim != 1 or data.dtype.kind not in "fiu":
            continue
        unit = "ms" if name.endswith("_ms") else STEP_SERIES_UNITS.get(name, "1")
        behavior.add(TimeSeries(name=name, data=data.astype(float), **clock, unit=unit,
                             description=f"/steps/{name} of the run file"))

    # Trials.
    tr = run["trials"]
    rows = np.asarray(st["trial"])
    for col, desc in [("trial", "trial number (1-based)"), ("latency", "escape latency (steps)"),
                      ("censored", "the goal was not reached within the step limit"),
                      ("optimal_latency", "straight-line latency (steps)"), ("wall_hits", "moves stopped by a wall"),
                      ("start_x_cm", "start position x (cm)"), ("start_y_cm", "start position y (cm)")]:
        nwb.add_trial_column(col, desc)
    for i, k in enumerate(np.asarray(tr["trial"])):
        idx = np.flatnonzero(rows == k)
        nwb.add_trial(
            start_time=float(start_ms[idx[0]] / 1000.0), stop_time=float(end_ms[idx[-1]] / 1000.0),
            trial=int(k), latency=int(tr["latency"][i]), censored=bool(tr["censored"][i]),
            optimal_latency=int(tr["optimal_latency"][i]), wall_hits=int(tr["wall_hits"][i]),
            start_x_cm=float(tr["start_cm"][i][0]), start_y_cm=float(tr["start_cm"][i][1]),
        )
    return nwb


def inspect(path: Path) -> int:
    """nwbinspector's checks; 1 when any is CRITICAL (schema violations are reported so too)."""
    from nwbinspector import Importance, inspect_nwbfile

    messages = list(inspect_nwbfile(nwbfile_path=str(path)))
    for m in messages:
        print(f"nwbinspector: {m.importance.name}: {m.check_function_name}: {m.location}: {m.message}")
    return 1 if any(m.importance == Importance.CRITICAL for m in messages) else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="spikenav run file (.h5)")
    ap.add_argument("-o", "--out", required=True, help="NWB file to write")
    ap.add_argument("--inspect", action="store_true", help="run nwbinspector on the result")
    a = ap.parse_args(argv)
    from pynwb import NWBHDF5IO

    try:
        run = io.load_run(a.run, spikes=True)
        nwb = build(run)
    except io.LayoutError as e:
        io.die(str(e))
    out = Path(a.out)
    tmp = out.with_name(out.stem + ".tmp.nwb")
    with NWBHDF5IO(str(tmp), "w") as f:
        f.write(nwb)
    os.replace(tmp, out)
    n_units = len(nwb.units) if nwb.units is not None else 0
    print(f"wrote {out}: {n_units} units, {len(run['steps']['trial'])} positions, {len(nwb.trials)} trials")
    return inspect(out) if a.inspect else 0


if __name__ == "__main__":
    sys.exit(main())
