"""Read an NWB file written by to_nwb.py back with pynwb and check it against its run file:
spike counts and spike times per unit, positions and the trials table equal the run file's,
the model text and seed are in the metadata, pynwb's validator finds no schema error and
nwbinspector no critical issue.

    python analysis/check_nwb.py RUN.h5 RUN.nwb

Exit status 1 listing every disagreement.
"""
import sys
from pathlib import Path

import numpy as np

from spikenav import io  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


def main(run_path: str, nwb_path: str) -> int:
    import pynwb
    from nwbinspector import Importance, inspect_nwbfile

    run = io.load_run(run_path, spikes=True)
    bad: list[str] = []
    with pynwb.NWBHDF5IO(nwb_path, "r") as f:
        nwb = f.read()
        units = nwb.units.to_dataframe()
        n_units = 0
        for pop in ("place_cells", "action_cells"):
            t, ids = io.trial_spikes(run, pop)
            n = io.population_size(run["model"], pop)
            rows = units[units["population"] == pop].sort_values("node_id")
            if list(rows["node_id"]) != list(range(n)):
                bad.append(f"{pop}: units have node ids {list(rows['node_id'])[:5]}…, want 0..{n - 1}")
                continue
            want = np.bincount(ids.astype(np.int64), minlength=n)
            got = np.array([len(s) for s in rows["spike_times"]])
            if not np.array_equal(got, want):
                bad.append(f"{pop}: spike counts differ in {np.sum(got != want)} units")
            for k, times in zip(rows["node_id"], rows["spike_times"]):
                if not np.array_equal(np.asarray(times), t[ids == k] / 1000.0):
                    bad.append(f"{pop}[{k}]: spike times differ")
                    break
            n_units += n
            if pop == "action_cells" and not np.allclose(rows["preferred_direction_rad"], io.preferred_directions(run["model"])):
                bad.append("action cells: preferred directions differ")
            if pop == "place_cells":
                c = io.place_field_centres(run["model"])
                if not (np.array_equal(rows["place_field_x_cm"], c[:, 0]) and np.array_equal(rows["place_field_y_cm"], c[:, 1])):
                    bad.append("place cells: place-field centres differ")
        if len(units) != n_units:
            bad.append(f"{len(units)} units, want {n_units}")
        pos = nwb.processing["behavior"]["Position"]["position"]
        if not np.array_equal(np.asarray(pos.data[:]), np.asarray(run["steps"]["position_cm"], float)):
            bad.append("positions differ")
        if abs(pos.conversion - 0.01) > 0 or pos.unit != "meters":
            bad.append(f"position unit {pos.unit} × {pos.conversion}, want cm = meters × 0.01")
        start_ms, _ = io.step_times_ms(run)
        if not np.allclose(pos.get_timestamps(), start_ms / 1000.0, rtol=0, atol=1e-9):
            bad.append("position times differ from the steps' start times")
        tr = nwb.trials.to_dataframe()
        want = run["trials"]
        for col, w in [("trial", want["trial"]), ("latency", want["latency"]), ("censored", want["censored"]),
                       ("optimal_latency", want["optimal_latency"]), ("wall_hits", want["wall_hits"]),
                       ("start_x_cm", np.asarray(want["start_cm"])[:, 0]), ("start_y_cm", np.asarray(want["start_cm"])[:, 1])]:
            if not np.array_equal(np.asarray(tr[col]), np.asarray(w)):
                bad.append(f"trials.{col} differs")
        if not np.all(tr["stop_time"] > tr["start_time"]) or not np.all(np.diff(tr["start_time"]) > 0):
            bad.append("trial start/stop times are not increasing")
        if run["model_text"] not in nwb.notes or f"seed = {run['seed']}" not in nwb.notes:
            bad.append("notes lack the model text or the seed")
    errors = pynwb.validate(path=nwb_path)
    bad += [f"pynwb.validate: {e}" for e in errors]
    critical = [m for m in inspect_nwbfile(nwbfile_path=nwb_path) if m.importance == Importance.CRITICAL]
    bad += [f"nwbinspector CRITICAL: {m.check_function_name}: {m.message}" for m in critical]
    for b in bad:
        print(f"{nwb_path}: {b}", file=sys.stderr)
    if not bad:
        print(f"{nwb_path}: {len(units)} units, {len(pos.data)} positions, {len(tr)} trials equal {run_path}; "
              "pynwb.validate and nwbinspector: no errors")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
