"""The second model kind through the package: `load_model("brzosko2017")`, a run with its own
trial columns, positions and spikes on the original's run clock, the run file `save` writes
(equal to the command line's) and `read_run` reads back, and Neo spike trains."""

import subprocess

import numpy as np
import pytest

import spikenav

SET = {"brzosko.task.timeout_ms": 1500}


@pytest.fixture(scope="module")
def brz():
    m = spikenav.load_model("brzosko2017", **SET)
    return spikenav.run(m, seed=3, trials=3, record_spikes=[1, 3], progress=False)


def test_a_run_has_the_kinds_trials_motion_and_spikes(brz):
    assert brz.kind == "brzosko2017" and brz.latency.shape == (3,)
    tr = brz.trials
    reached = ~np.isnan(tr["time_to_goal_ms"])
    assert np.all(tr["goal_index"] == 0) and np.all(tr["goal_x_au"] == 1.5)
    assert np.array_equal(tr["censored"], ~reached)
    assert np.all(brz.latency[reached] == tr["time_to_goal_ms"][reached])
    mo = brz.motion
    # position_every_ms = 1: every step of every trial, the closing step included.
    assert mo["trial"].size == tr["duration_ms"].sum() and np.all(np.abs(mo["x_au"]) < 2.1)
    assert brz.weights.shape == (40, 121)
    assert brz.spike_trials == [1, 3]
    for k in (1, 3):
        a, b = brz.trial_window_ms(k)
        assert (a, b) == ((k - 1) * 1500.0, k * 1500.0)
        for pop in ("place_cells", "action_cells"):
            t, ids = brz.spikes(pop, trial=k)
            assert t.size > 0 and np.all((t > a) & (t <= b)) and t.size == ids.size
    with pytest.raises(ValueError, match="trial=2: its spikes were not recorded; recorded trials: 1, 3"):
        brz.spikes("action_cells", trial=2)
    trains = brz.to_neo("place_cells", trial=3)
    assert len(trains) == 121 and sum(len(s) for s in trains) == brz.spikes("place_cells", trial=3)[0].size


def test_save_writes_the_cli_file_and_read_run_gives_the_run_back(brz, root, cli, tmp_path):
    saved = brz.save(tmp_path / "py.h5")
    args = [str(cli), "run", str(root / "models/brzosko2017.toml"), "--seed", "3", "--trials", "3",
            "--record-spikes", "1,3", "--set", "brzosko.task.timeout_ms=1500", "--out", str(tmp_path / "cli.h5")]
    subprocess.run(args, check=True, capture_output=True)
    cmp = subprocess.run([str(cli), "compare-summaries", "--ignore-provenance", str(tmp_path / "cli.h5"), str(saved)],
                         capture_output=True, text=True)
    # The two builds' provenance (git revision, and the digest over it) aside, nothing differs.
    differ = [ln for ln in (cmp.stdout + cmp.stderr).splitlines()
              if ln.startswith("/") and "hold identical" not in ln
              and not ln.startswith(("/@git_revision", "/@attribute_digests"))]
    assert not differ, cmp.stdout + cmp.stderr
    assert cmp.returncode == 0 or "/@attribute_digests" in cmp.stdout + cmp.stderr, cmp.stdout + cmp.stderr
    back = spikenav.read_run(saved)
    assert back.kind == "brzosko2017"
    for group in ("trials", "motion"):
        a, b = getattr(brz, group), getattr(back, group)
        assert a.keys() == b.keys() and a
        for k in a:
            assert np.array_equal(a[k], b[k], equal_nan=True), f"{group}/{k}"
    assert np.array_equal(back.spikes("action_cells", trial=3)[0], brz.spikes("action_cells", trial=3)[0])
