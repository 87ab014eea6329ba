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

A brzosko2017 run file (docs/brzosko2017.md; `build_brzosko`) goes where its own data belong:
- `units`: the 121 place cells, then the 40 action neurons, with `population`, `node_id`,
  `place_field_x_au` / `place_field_y_au` (the centres of `/cells/place_cells/centre_au`; NaN
  for action neurons), `preferred_direction_rad` (the headings of
  `/cells/action_cells/heading_rad`, clockwise from +y; NaN for place cells), the spike times
  (s, the original's run clock: trial K's step n at ((K − 1)·timeout + n) ms) and the
  observation intervals (the recorded trials, from their start to their last step).
- `processing/behavior/Position/position_trial_K`: trial K's position after each move, a
  `SpatialSeries` in the model's arbitrary units with its starting time and rate (one sample
  every `brzosko.recording.position_every_ms`); one series per trial, since the run clock
  jumps to the next trial's start after an early end.
- `events/goal_entry`, `events/old_goal_entry` (EventsTable): the entry into the goal in force
  (the reward) and the first entry into the previous goal, with their trial and goal index.
- `processing/plasticity/final_weights`: one row per synapse, place cell → action neuron, with
  its weight at the end of the run (`/weights/final`).
- `trials`: start and stop (s), `rewarded` and every per-trial column of `/trials` with its
  units; `epochs`: one per goal of the schedule. The task (`/task`) and the goal schedule are
  in `protocol`.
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


def new_nwbfile(run: dict, kind: str, model: str, **fields):
    """The NWBFile of one run file, with what every kind shares: identifier, session, the model
    text and seed as notes, the source script, and the simulated subject (`model` names it);
    `fields` adds the kind's own (session_description, experiment_description, keywords, …)."""
    from pynwb import NWBFile
    from pynwb.file import Subject

    return NWBFile(
        identifier=f"spikenav-{kind}-seed{run['seed']}-run{run['run_index']}-{Path(run['path']).stem}",
        session_start_time=SESSION_START,
        session_id=f"seed {run['seed']}, run index {run['run_index']}",
        notes=f"seed = {run['seed']}\nrun_index = {run['run_index']}\n\n{run['model_text']}",
        source_script=f"spikenav {run['version']} (analysis/to_nwb.py)",
        source_script_file_name="to_nwb.py",
        subject=Subject(subject_id=f"spikenav-seed{run['seed']}-run{run['run_index']}", sex="U", age="P0D",
                        description=f"simulated agent: {model}; no species, age 0 = created at the start of the run"),
        **fields,
    )


def build(run: dict):
    from pynwb import TimeSeries
    from pynwb.behavior import Position, SpatialSeries
    from pynwb.misc import Units

    cfg = run["model"]
    desc = cfg.get("model", {}).get("description", "") or f"spikenav {run['kind']} model"
    nwb = new_nwbfile(
        run, run["kind"], "the Strösslin & Gerstner (2003) navigation model",
        session_description=f"spikenav {run['kind']} model: {len(run['trials']['trial'])} trials of the "
                            "Morris water-maze task (Strösslin & Gerstner 2003)",
        experiment_description=desc,
        keywords=["spikenav", "simulation", "reinforcement learning", "place cells", "STDP"],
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


def build_brzosko(run: dict):
    """The NWB file of a brzosko2017 run file read by `brzosko2017.read_run_file`."""
    from hdmf.common import DynamicTable, VectorData
    from pynwb.behavior import Position, SpatialSeries
    from pynwb.misc import Units

    import brzosko2017 as bz

    cfg, task, tr = run["model"], run["task"], run["trials"]
    b = cfg["brzosko"]
    timeout = float(task["timeout_ms"])
    n_trials = len(tr["trial"])
    ach = "+ACh" if b["plasticity"].get("ach", True) else "−ACh"
    desc = cfg.get("model", {}).get("description", "") or "spikenav brzosko2017 model"
    goals = bz.goals(run)
    goal_text = "; ".join(f"goal {i + 1} from trial {g['from_trial']}: centre ({g['x_au']}, {g['y_au']}) a.u., "
                          f"radius {g['radius_au']} a.u." for i, g in enumerate(goals))
    h = task["half_side_au"]
    nwb = new_nwbfile(
        run, "brzosko2017", "the Brzosko et al. (2017) navigation model",
        session_description=f"spikenav brzosko2017 model ({ach}): {n_trials} trials of the open-field navigation "
                            "task of Brzosko et al. 2017 (eLife 6:e27756)",
        experiment_description=desc,
        protocol=(f"open field [-{h}, {h}]² (a.u.), walls push back {task['wall_push_au']} a.u.; start "
                  f"({task['start_x_au']}, {task['start_y_au']}) every trial; timeout {timeout:g} ms; the trial "
                  f"ends {task['post_reward_ms']:g} ms after the goal entry (+2 steps); {goal_text}; acetylcholine "
                  f"{'on' if ach == '+ACh' else 'off'}"),
        keywords=["spikenav", "simulation", "reward-based navigation", "place cells", "STDP", "neuromodulation",
                  "eligibility trace"],
    )
    start_s = (tr["trial"].astype(float) - 1) * timeout / 1000.0
    stop_s = start_s + np.asarray(tr["duration_ms"], float) / 1000.0

    # Units: place cells, then action neurons, over the recorded trials.
    recorded = io.recorded_spike_trials(run) if run["spikes"] else []
    if recorded:
        obs = [[float(start_s[k - 1]), float(stop_s[k - 1])] for k in recorded]
        nwb.units = Units(name="units", resolution=float(b["task"].get("dt_ms", 1.0)) / 1000.0,
                          description="place cells (Bernoulli spikes each 1 ms step) and SRM0 action neurons "
                                      "(escape noise); spikes of the recorded trials only (obs_intervals)")
        nwb.add_unit_column("population", "SONATA population: place_cells or action_cells")
        nwb.add_unit_column("node_id", "node id within the population (SONATA node_ids)")
        nwb.add_unit_column("preferred_direction_rad",
                            "action neuron's heading theta_j (rad, clockwise from +y); NaN for place cells")
        nwb.add_unit_column("place_field_x_au", "place-field centre x (a.u.); NaN for action neurons")
        nwb.add_unit_column("place_field_y_au", "place-field centre y (a.u.); NaN for action neurons")
        for pop in ("place_cells", "action_cells"):
            t, ids = io.trial_spikes(run, pop)
            order = np.argsort(ids, kind="stable")
            t, ids = t[order], ids[order]
            n = len(run["centres"]) if pop == "place_cells" else len(run["headings"])
            bounds = np.searchsorted(ids, np.arange(n + 1, dtype=np.uint64))
            pc = pop == "place_cells"
            for k in range(n):
                nwb.add_unit(
                    spike_times=np.sort(t[bounds[k]:bounds[k + 1]]) / 1000.0,
                    obs_intervals=obs,
                    population=pop,
                    node_id=k,
                    preferred_direction_rad=float("nan") if pc else float(run["headings"][k]),
                    place_field_x_au=float(run["centres"][k, 0]) if pc else float("nan"),
                    place_field_y_au=float(run["centres"][k, 1]) if pc else float("nan"),
                )

    mo = run["motion"]
    if mo and len(mo.get("trial", [])):
        behavior = nwb.create_processing_module("behavior", "the agent's path (/motion of the run file)")
        pos = Position(name="Position")
        every = run["position_every_ms"]
        trial_of = np.asarray(mo["trial"]).astype(int)
        for k in np.unique(trial_of):
            sel = trial_of == k
            t_ms = np.asarray(mo["time_ms"], float)[sel]
            xy = np.column_stack([np.asarray(mo["x_au"], float)[sel], np.asarray(mo["y_au"], float)[sel]])
            t_run = ((k - 1) * timeout + t_ms) / 1000.0
            regular = len(t_ms) < 2 or np.all(np.diff(t_ms) == every)
            clock = {"starting_time": float(t_run[0]), "rate": 1000.0 / every} if regular else {"timestamps": t_run}
            pos.add_spatial_series(SpatialSeries(
                name=f"position_trial_{k:0{len(str(n_trials))}d}", data=xy, **clock, unit="n.a.",
                reference_frame=f"arena centre (0, 0); x, y in the model's arbitrary units (a.u.; no physical "
                                f"length), the arena [-{h}, {h}]²",
                description=f"trial {k}: position after each step's move and wall push, every {every} ms "
                            "(/motion of the run file; time = (trial − 1)·timeout + ms of the trial)",
            ))
        behavior.add(pos)

    # Goal entries: the reward (the goal in force) and the first entry into the previous goal.
    t_goal = np.asarray(tr["time_to_goal_ms"], float)
    hit = ~np.isnan(t_goal)
    t_old = np.asarray(tr.get("old_goal_first_ms", np.full(n_trials, np.nan)), float)
    gidx = np.asarray(tr["goal_index"]).astype(int)
    for name, times, shift, what in [
        ("goal_entry", t_goal, 0, "first step inside the goal in force: the reward (the trial ends "
                                  f"{task['post_reward_ms']:g} ms later, DA at its end)"),
        ("old_goal_entry", t_old, 1, "first step inside the previous goal after the goal moved (not rewarded)"),
    ]:
        ok = ~np.isnan(times)
        if not ok.any():
            continue
        ev = nwb.create_events_table(name=name, description=f"{what}; times on the run clock, (trial − 1)·timeout + "
                                                            "ms of the trial (/trials of the run file)")
        ev.add_column("trial", "trial of the entry (1-based)")
        ev.add_column("goal_index", "index of the goal entered in the schedule (0-based)")
        for k in np.flatnonzero(ok):
            ev.add_row(timestamp=float(((k) * timeout + times[k]) / 1000.0), trial=int(tr["trial"][k]),
                       goal_index=int(gidx[k] - shift))

    if run["weights"] is not None:
        w = np.asarray(run["weights"], float)
        post, pre = np.meshgrid(np.arange(w.shape[0]), np.arange(w.shape[1]), indexing="ij")
        plast = nwb.create_processing_module("plasticity", "the synapses place cell → action neuron")
        plast.add(DynamicTable(name="final_weights", description="feed-forward weight w_ij at the end of the run "
                                                                  "(/weights/final of the run file)", columns=[
            VectorData(name="place_cell", data=pre.ravel(), description="node id of the presynaptic place cell"),
            VectorData(name="action_neuron", data=post.ravel(), description="node id of the postsynaptic action neuron"),
            VectorData(name="weight", data=w.ravel(), description="weight (the model's units, bounds "
                                                                   f"[{b['plasticity']['w_min']}, {b['plasticity']['w_max']}])"),
        ]))

    # Trials and the goal epochs.
    nwb.add_trial_column("rewarded", "the goal in force was reached before the timeout")
    cols = []
    for name, v in tr.items():
        v = np.asarray(v)
        if v.ndim != 1 or v.dtype.kind not in "biuf":
            continue
        units, d = run["trial_units"].get(name, ("", ""))
        nwb.add_trial_column(name, f"{d} ({units})" if units and units != "1" else d or name)
        cols.append(name)
    for i in range(n_trials):
        row = {}
        for name in cols:
            v = np.asarray(tr[name])[i]
            integral = v.dtype.kind in "iu" or name.endswith("_index")
            row[name] = bool(v) if v.dtype.kind == "b" else (int(v) if integral else float(v))
        nwb.add_trial(start_time=float(start_s[i]), stop_time=float(stop_s[i]), rewarded=bool(hit[i]), **row)
    for i, g in enumerate(goals):
        first = int(g["from_trial"])
        last = int(goals[i + 1]["from_trial"]) - 1 if i + 1 < len(goals) else n_trials
        if first > n_trials:
            break
        nwb.add_epoch(start_time=float(start_s[first - 1]), stop_time=float(stop_s[min(last, n_trials) - 1]),
                      tags=[f"goal {i + 1}"])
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
        brzosko = io.model_kind(a.run) == "brzosko2017"
        if brzosko:
            sys.path.insert(0, str(Path(__file__).resolve().parent))
            import brzosko2017 as bz

            run = bz.read_run_file(a.run)
            nwb = build_brzosko(run)
        else:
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
    n_pos = len(run["motion"].get("trial", [])) if brzosko else len(run["steps"]["trial"])
    print(f"wrote {out}: {n_units} units, {n_pos} positions, {len(nwb.trials)} trials")
    return inspect(out) if a.inspect else 0


if __name__ == "__main__":
    sys.exit(main())
