"""The package's calls: errors carry field, value and range; results hold what the run
recorded (Ctrl-C: test_interrupt.py)."""

import subprocess

import numpy as np
import pytest

import spikenav


def test_out_of_range_override_names_field_value_and_range(root):
    with pytest.raises(spikenav.ModelError) as e:
        spikenav.load_model(root / "models/rate.toml", **{"learning.eta": -1})
    assert isinstance(e.value, ValueError)
    assert (e.value.field, e.value.value, e.value.allowed) == ("learning.eta", "-1", "> 0")
    assert "learning.eta = -1 is out of range: allowed > 0" in str(e.value)
    with pytest.raises(spikenav.ModelError) as e:
        spikenav.load_model(root / "models/rate.toml", **{"learning.no_such_key": 1})
    assert e.value.field == "learning.no_such_key" and e.value.value is None


def test_same_error_text_as_the_cli(root, cli, monkeypatch):
    monkeypatch.chdir(root)
    p = subprocess.run([str(cli), "run", "models/rate.toml", "--set", "learning.tau_c_ms=-5"], cwd=root,
                       capture_output=True, text=True)
    with pytest.raises(spikenav.ModelError) as e:
        spikenav.load_model("models/rate.toml", **{"learning.tau_c_ms": -5})
    assert p.returncode != 0 and str(e.value) in p.stderr


def test_a_spiking_run_returns_its_records(root):
    m = spikenav.load_model(root / "models/spiking.toml", **{"task.max_steps": 100})
    r = spikenav.run(m, seed=2, trials=2, record_spikes=[2], progress=False)
    assert r.latency.shape == (2,) and r.latency.dtype == np.uint32
    n = len(r.steps["trial"])
    assert n == r.latency.sum() and r.steps["position_cm"].shape == (n, 2)
    assert r.weights.shape[0] == 36 or r.weights.ndim == 2
    t, ids = r.spikes("action_cells", trial=2)
    a, b = r.trial_window_ms(2)
    assert t.size > 0 and np.all((t > a) & (t <= b)) and t.size == ids.size
    with pytest.raises(ValueError, match="trial=1: its spikes were not recorded; recorded trials: 2"):
        r.spikes("action_cells", trial=1)
    trains = r.to_neo("action_cells", trial=2)
    assert sum(len(s) for s in trains) == t.size


def test_shadow_of_a_rate_model_is_refused(root):
    with pytest.raises(ValueError, match="shadow=True runs the rate model alongside a spiking model"):
        spikenav.run(spikenav.load_model(root / "models/rate.toml"), trials=1, shadow=True, progress=False)
