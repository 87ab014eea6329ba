"""The users' tools on a brzosko2017 run file: analysis/to_nwb.py writes an NWB file that pynwb
reads back with the run file's spikes, positions and trials and in which nwbinspector finds
no critical issue; analysis/replay.py animates a trial and draws every trial's path.

The run: 4 trials of 3 s, seed 5, the goal near the start and moved at trial 3 (so that trials
end early, at the goal, and the previous goal is entered), spikes of trials 2 and 3."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

SEED, TRIALS, RECORDED = 5, 4, (2, 3)


@pytest.fixture(scope="module")
def run_file(root, cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("brzosko-exports")
    text = (root / "models/brzosko2017.toml").read_text()
    for old, new in [("from_trial = 1\nx_au = 1.5\ny_au = 1.5", "from_trial = 1\nx_au = 0.5\ny_au = 0.5"),
                     ("from_trial = 21\nx_au = -1.5\ny_au = -1.5", "from_trial = 3\nx_au = -0.5\ny_au = -0.5")]:
        assert old in text
        text = text.replace(old, new)
    (d / "short.toml").write_text(text)
    out = d / "run.h5"
    subprocess.run([str(cli), "run", str(d / "short.toml"), "--seed", str(SEED), "--trials", str(TRIALS),
                    "--record-spikes", ",".join(map(str, RECORDED)), "--set", "brzosko.task.timeout_ms=3000",
                    "--out", str(out)], check=True, capture_output=True)
    with h5py.File(out, "r") as f:
        t = f["trials"]
        # What the run must hold for the checks below to mean something.
        assert np.isfinite(t["time_to_goal_ms"][:]).any() and np.isnan(t["time_to_goal_ms"][:]).any()
        assert (t["duration_ms"][:] < 3000).any() and np.isfinite(t["old_goal_first_ms"][:]).any()
    return out


def tool(root, name, *args):
    r = subprocess.run([sys.executable, str(root / "analysis" / name), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_nwb_holds_the_run_files_units_positions_and_trials(root, run_file, tmp_path):
    from pynwb import NWBHDF5IO

    nwb_path = tmp_path / "run.nwb"
    out = tool(root, "to_nwb.py", run_file, "-o", nwb_path, "--inspect")
    assert "161 units" in out, out
    assert "CRITICAL" not in out, out
    # Of nwbinspector's best-practice violations only the simulated subject's missing species
    # remains (spikes outside the observation intervals, units, orientation: none).
    violations = {ln.split(": ")[2] for ln in out.splitlines() if "BEST_PRACTICE_VIOLATION" in ln}
    assert violations <= {"check_subject_species_exists"}, out
    with h5py.File(run_file, "r") as f:
        spikes = {p: (f[f"spikes/{p}/timestamps"][()], f[f"spikes/{p}/node_ids"][()]) for p in ("place_cells", "action_cells")}
        motion = {k: f[f"motion/{k}"][()] for k in ("trial", "time_ms", "x_au", "y_au")}
        trials = {k: f[f"trials/{k}"][()] for k in f["trials"]}
        centres = f["cells/place_cells/centre_au"][()]
        headings = f["cells/action_cells/heading_rad"][()]
        weights = f["weights/final"][()]
        timeout = float(f["task"].attrs["timeout_ms"])
    with NWBHDF5IO(str(nwb_path), "r") as io:
        nwb = io.read()
        units = nwb.units.to_dataframe()
        # Units: every cell of both populations, each with the run file's spikes and geometry.
        for pop, n in (("place_cells", 121), ("action_cells", 40)):
            u = units[units["population"] == pop]
            assert list(u["node_id"]) == list(range(n)), pop
            t, ids = spikes[pop]
            counts = np.bincount(ids.astype(np.int64), minlength=n)
            assert np.array_equal([len(s) for s in u["spike_times"]], counts), pop
            for k in range(n):
                assert np.allclose(np.sort(u["spike_times"].iloc[k]) * 1000.0, np.sort(t[ids == k]), atol=1e-9)
        pc = units[units["population"] == "place_cells"]
        ac = units[units["population"] == "action_cells"]
        assert np.array_equal(pc[["place_field_x_au", "place_field_y_au"]].to_numpy(), centres)
        assert np.array_equal(ac["preferred_direction_rad"].to_numpy(), headings)
        assert np.isnan(pc["preferred_direction_rad"]).all() and np.isnan(ac["place_field_x_au"]).all()
        # Spikes only within the recorded trials' observation intervals.
        obs = np.asarray(units["obs_intervals"].iloc[0])
        starts = (np.array(RECORDED) - 1) * timeout / 1000.0
        assert np.allclose(obs[:, 0], starts)
        assert np.allclose(obs[:, 1], starts + trials["duration_ms"][np.array(RECORDED) - 1] / 1000.0)
        # Positions: one regular series per trial, the run file's samples on the run clock.
        pos = nwb.processing["behavior"]["Position"]
        assert len(pos.spatial_series) == TRIALS
        xy, times = [], []
        for k in range(1, TRIALS + 1):
            s = pos.spatial_series[f"position_trial_{k}"]
            assert s.rate == 1000.0 and s.timestamps is None
            d = np.asarray(s.data[:])
            xy.append(d)
            times.append(s.starting_time + np.arange(len(d)) / s.rate)
        xy, times = np.vstack(xy), np.concatenate(times)
        assert np.array_equal(xy, np.column_stack([motion["x_au"], motion["y_au"]]))
        assert np.allclose(times * 1000.0, (motion["trial"] - 1) * timeout + motion["time_ms"], atol=1e-6)
        # Trials: start, stop, rewarded and the run file's columns.
        tr = nwb.trials.to_dataframe()
        assert len(tr) == TRIALS
        assert np.allclose(tr["start_time"], np.arange(TRIALS) * timeout / 1000.0)
        assert np.allclose(tr["stop_time"] - tr["start_time"], trials["duration_ms"] / 1000.0)
        assert np.array_equal(tr["rewarded"].to_numpy(), np.isfinite(trials["time_to_goal_ms"]))
        for k in ("time_to_goal_ms", "old_goal_first_ms", "goal_index", "goal_x_au", "duration_ms"):
            assert np.array_equal(tr[k].to_numpy(float), trials[k].astype(float), equal_nan=True), k
        ev = nwb.get_events_table("goal_entry").to_dataframe()
        hit = np.isfinite(trials["time_to_goal_ms"])
        assert np.allclose(ev["timestamp"] * 1000.0, np.flatnonzero(hit) * timeout + trials["time_to_goal_ms"][hit])
        old = nwb.get_events_table("old_goal_entry").to_dataframe()
        assert list(old["trial"]) == list(trials["trial"][np.isfinite(trials["old_goal_first_ms"])])
        assert len(nwb.epochs) == 2
        w = nwb.processing["plasticity"]["final_weights"].to_dataframe()
        assert np.array_equal(w["weight"].to_numpy().reshape(weights.shape), weights)


def test_replay_animates_a_trial_and_draws_every_path(root, run_file, tmp_path):
    from PIL import Image

    gif = tmp_path / "t2.gif"
    out = tool(root, "replay.py", run_file, "--trial", "2", "--every", "100", "-o", gif)
    with h5py.File(run_file, "r") as f:
        n = int(np.sum(f["motion/trial"][()] == 2))
        n_all = len(f["motion/trial"])
    frames = len(range(0, n, 100))
    assert f"{frames} frames" in out, out
    assert Image.open(gif).n_frames == frames
    # A trial without spikes, a part of it, and one frame as an image.
    gif4 = tmp_path / "t4.gif"
    tool(root, "replay.py", run_file, "--trial", "4", "--steps", "1:500", "--every", "50", "-o", gif4)
    assert Image.open(gif4).n_frames == 10
    png = tmp_path / "frame.png"
    tool(root, "replay.py", run_file, "--trial", "3", "--frame", "400", "-o", png)
    assert png.stat().st_size > 20_000
    paths = tmp_path / "paths.png"
    out = tool(root, "replay.py", run_file, "--paths", "-o", paths)
    assert f"the paths of {TRIALS} trials, {n_all} positions" in out and paths.stat().st_size > 20_000


def test_a_run_without_positions_or_spikes_exports_its_trials(root, cli, tmp_path):
    """An experiment's run file (position_every_ms = 0, no spike trials): trials and weights only."""
    from pynwb import NWBHDF5IO

    run = tmp_path / "lean.h5"
    subprocess.run([str(cli), "run", str(root / "models/brzosko2017.toml"), "--seed", "1", "--trials", "2",
                    "--set", "brzosko.task.timeout_ms=1000", "--set", "brzosko.recording.position_every_ms=0",
                    "--out", str(run)], check=True, capture_output=True)
    out = tool(root, "to_nwb.py", run, "-o", tmp_path / "lean.nwb", "--inspect")
    assert "0 units, 0 positions, 2 trials" in out, out
    with NWBHDF5IO(str(tmp_path / "lean.nwb"), "r") as io:
        nwb = io.read()
        assert nwb.units is None and "behavior" not in nwb.processing and len(nwb.trials) == 2
    r = subprocess.run([sys.executable, str(root / "analysis/replay.py"), str(run), "--trial", "1", "-o",
                        str(tmp_path / "x.gif")], capture_output=True, text=True)
    assert r.returncode != 0 and "no positions" in r.stderr, r.stdout + r.stderr
