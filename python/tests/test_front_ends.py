"""experiment, protocol and validate from Python give what the command line gives."""

import subprocess

import h5py
import numpy as np
import pytest

import spikenav


def _datasets(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda k, v: out.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset) else None)
    return out


def _bits(x):
    """Values as bytes; strings (object arrays) as their list."""
    x = np.asarray(x)
    return (x.dtype.str, x.shape, x.tolist() if x.dtype.kind == "O" else x.tobytes())


def _same(a: dict, b: dict) -> list:
    """The datasets whose dtype, shape or bits differ."""
    assert sorted(a) == sorted(b)
    return [k for k in a if _bits(a[k]) != _bits(b[k])]


def test_experiment_summary_equals_the_cli(cli, small_tuned, tmp_path, monkeypatch):
    monkeypatch.chdir(small_tuned.parents[1])  # a relative experiment path, as a user types it
    args = dict(seeds=2, trials=3, models=["rate"])
    s = spikenav.experiment("experiments/tau_sweep.toml", out=tmp_path / "py", jobs=2, progress=False, **args)
    subprocess.run([str(cli), "experiment", "experiments/tau_sweep.toml", "--out", str(tmp_path / "cli"),
                    "--jobs", "1", "--seeds", "2", "--trials", "3", "--model", "rate"], check=True, capture_output=True)
    # tau_sweep.toml is tuned ([tune]): its summary is that of the report stage.
    assert not _same(_datasets(tmp_path / "py/report/summary.h5"), _datasets(tmp_path / "cli/report/summary.h5"))
    assert s.runs["latency"].shape == (8 * 2, 3)
    assert list(s.groups["n_runs"]) == [2] * 8
    frame = s.groups_frame()
    assert len(frame) == 8 and "criterion_mean" in frame


def test_protocol_equals_the_cli(root, cli, tmp_path):
    p = spikenav.protocol(root / "protocols/window.toml", out=tmp_path / "py.h5")
    subprocess.run([str(cli), "protocol", "protocols/window.toml", "--out", str(tmp_path / "cli.h5")], cwd=root,
                   check=True, capture_output=True)
    assert not _same(_datasets(tmp_path / "py.h5"), _datasets(tmp_path / "cli.h5"))
    assert len(p["variants"]) >= 1 and len(p["variants"][0]["traces"]) == len(p["sweep_values"])


def test_validate_refuses_a_rate_model(root):
    with pytest.raises(ValueError, match="validate needs a spiking model"):
        spikenav.validate(model=root / "models/rate.toml", progress=False)


def test_experiment_axes_equal_the_cli_axis(root, cli, tmp_path):
    # A model file in place of the experiment file: a one-model sweep over the inline axes.
    args = dict(seeds=2, trials=3, axes={"learning.tau_c_ms": [100, 448.142], "learning.gamma": [0.9]})
    s = spikenav.experiment(root / "models/rate.toml", out=tmp_path / "py", jobs=2, progress=False, **args)
    subprocess.run([str(cli), "experiment", "models/rate.toml", "--out", str(tmp_path / "cli"), "--jobs", "1",
                    "--seeds", "2", "--trials", "3", "--axis", "learning.tau_c_ms=100,448.142",
                    "--axis", "learning.gamma=0.9"], cwd=root, check=True, capture_output=True)
    assert not _same(_datasets(tmp_path / "py/summary.h5"), _datasets(tmp_path / "cli/summary.h5"))
    assert s.runs["latency"].shape == (2 * 2, 3)
    assert list(s.groups["n_runs"]) == [2, 2]


def test_experiment_axes_refuse_a_bad_key_or_value_naming_the_key(root, tmp_path):
    model = root / "models/rate.toml"
    with pytest.raises(spikenav.ModelError, match="no such key `learning.tau_c`.*did you mean `learning.tau_c_ms`"):
        spikenav.experiment(model, out=tmp_path / "a", progress=False, axes={"learning.tau_c": [100]})
    with pytest.raises(spikenav.ModelError, match="learning.tau_c_ms = -5 is out of range: allowed ≥ 0"):
        spikenav.experiment(model, out=tmp_path / "b", progress=False, axes={"learning.tau_c_ms": [-5]})
    with pytest.raises(TypeError, match="axes\\['learning.gamma'\\]"):
        spikenav.experiment(model, out=tmp_path / "c", progress=False, axes={"learning.gamma": 0.9})
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
