"""The package reads like Python: models by name from any folder, overrides as nested dicts,
a Model readable as a mapping, tidy frames, a clean namespace, and argument errors that name
the argument and its range in Python's terms."""

import subprocess
import sys

import numpy as np
import pytest

import spikenav

QUICK = {"task.max_steps": 60}


def test_models_load_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert {"rate", "spiking"} <= set(spikenav.models())
    assert "fig2" in spikenav.experiments() and "window" in spikenav.protocols()
    m = spikenav.load_model("spiking")
    assert m.kind == "spiking" and m.source.name == "spiking.toml"
    # The README's path form works outside the repository too: the shipped file.
    assert spikenav.load_model("models/rate.toml").kind == "rate"
    with pytest.raises(FileNotFoundError, match=r"path='nosuch'.*shipped: .*'rate', 'spiking'"):
        spikenav.load_model("nosuch")


def test_nested_dict_overrides_equal_dotted_keys():
    a = spikenav.load_model("spiking", learning={"tau_c_ms": 5}, task={"max_steps": 70})
    b = spikenav.load_model("spiking", **{"learning.tau_c_ms": 5, "task.max_steps": 70})
    c = spikenav.load_model("spiking", {"learning.tau_c_ms": 5}, task={"max_steps": 70})
    assert a.to_toml() == b.to_toml() == c.to_toml()
    assert a["learning.tau_c_ms"] == 5


def test_override_keys_that_could_inject_are_refused():
    for key in ["learning.eta = 0.7 #", "learning.eta\ntask.max_steps", "a..b", "x=1"]:
        with pytest.raises(ValueError, match="expected a dotted key of names"):
            spikenav.load_model("rate", **{key: 1})


def test_a_model_is_a_readable_mapping_whose_repr_shows_what_differs_from_its_file():
    base = spikenav.load_model("spiking")
    m = spikenav.load_model("spiking", learning={"tau_c_ms": 1000})
    assert "learning.tau_c_ms" in m.keys() and len(m) == len(base) > 20
    assert m["learning.tau_c_ms"] == 1000 and m["learning"]["tau_c_ms"] == 1000
    assert m.overrides == {"learning.tau_c_ms": (base["learning.tau_c_ms"], 1000.0)}
    assert "learning.tau_c_ms=1000.0" in repr(m) and base.overrides == {}
    with pytest.raises(KeyError, match="no such parameter"):
        m["learning.nosuch"]
    n = m.with_overrides(task={"max_steps": 77})
    assert n["task.max_steps"] == 77 and n["learning.tau_c_ms"] == 1000


def test_version_all_and_a_clean_namespace():
    assert spikenav.__version__.count(".") >= 2
    public = [n for n in dir(spikenav) if not n.startswith("_")]
    for name in ("np", "json", "sys", "math", "Path", "Any"):
        assert name not in public, name
    assert set(spikenav.__all__) - {"__version__"} <= set(public)
    for name in spikenav.__all__:
        assert getattr(spikenav, name) is not None


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(seed=-1), ValueError, "seed=-1 is out of range: allowed 0 ≤ seed ≤ 18446744073709551615"),
        (dict(seed=1.5), TypeError, "seed=1.5: expected an integer"),
        (dict(trials=0), ValueError, "trials=0 is out of range: allowed trials ≥ 1"),
        (dict(trials=3, record_spikes=[1, 9]), ValueError, "record_spikes=[1, 9]: trial 9 is out of range"),
        (dict(trials=3, record_synapses="field", synapse_trials=[2, 5]), ValueError,
         "synapse_trials=[2, 5]: trial 5 is out of range: allowed 1 ≤ trial ≤ 3"),
        (dict(trials=3, record_synapses="x" * 1_000_000), ValueError, "characters)"),
        (dict(shadow="yes"), TypeError, "shadow='yes': expected True or False"),
    ],
)
def test_run_argument_errors_speak_python(kwargs, error, text):
    m = spikenav.load_model("spiking", **QUICK)
    with pytest.raises(error) as e:
        spikenav.run(m, progress=False, **kwargs)
    msg = str(e.value)
    assert text in msg, msg
    assert "--" not in msg and len(msg) < 2000, msg


def test_run_takes_a_model_name_or_path_and_save_refuses_none(tmp_path):
    r = spikenav.run("models/rate.toml", trials=2, progress=False)
    assert r.kind == "rate"
    with pytest.raises(TypeError, match="path=None: expected a path"):
        r.save(None)
    assert not (tmp_path / "None").exists()
    with pytest.raises(ValueError, match="shadow=True runs the rate model alongside a spiking model"):
        spikenav.run("rate", trials=1, shadow=True, progress=False)


def test_spikes_of_an_unrecorded_trial_raise_naming_the_recorded_ones(tmp_path):
    m = spikenav.load_model("spiking", **QUICK)
    r = spikenav.run(m, seed=2, trials=3, record_spikes=[1, 3], progress=False)
    assert r.spike_trials == [1, 3]
    assert r.spikes("action_cells", trial=3)[0].size > 0
    with pytest.raises(ValueError, match=r"trial=2: its spikes were not recorded; recorded trials: 1, 3"):
        r.spikes("action_cells", trial=2)
    with pytest.raises(ValueError, match="recorded trials: 1, 3"):
        spikenav.to_neo(r, "action_cells", trial=2)
    with pytest.raises(ValueError, match=r"spikes of trial 2 were not recorded \(recorded trials: 1, 3\)"):
        spikenav.to_neo(r.save(tmp_path / "r.h5"), "action_cells", trial=2)
    with pytest.raises(ValueError, match="recorded no spikes"):
        spikenav.run(m, trials=1, progress=False).spikes("action_cells")


def test_trials_frame_is_one_row_per_trial():
    r = spikenav.run("rate", seed=3, trials=4, progress=False)
    f = r.trials_frame()
    assert list(f["trial"]) == [1, 2, 3, 4] and list(f["latency"]) == list(r.latency)
    assert {"start_x_cm", "start_y_cm", "censored"} <= set(f.columns)
    s = r.steps_frame()
    assert len(s) == r.latency.sum() and {"position_x_cm", "position_y_cm"} <= set(s.columns)


def test_experiment_frames_with_more_blocks_than_groups(tmp_path):
    # fig2's rate model alone: one group, five blocks of trials.
    res = spikenav.experiment("fig2", out=tmp_path / "e", seeds=2, trials=50, models=["rate"], progress=False)
    assert len(res.groups["blocks"]) > len(res.groups["model"]) == 1
    g = res.groups_frame()
    assert len(g) == 1 and {"model", "criterion_mean", "n_runs", "point_label"} <= set(g.columns)
    assert g["model"][0] == "rate" and g["n_runs"][0] == 2
    b = res.blocks_frame()
    assert len(b) == len(res.groups["blocks"]) and {"block_first", "block_last", "mean_latency"} <= set(b.columns)
    np.testing.assert_array_equal(b["mean_latency"], res.groups["mean_latency"][0])
    runs = res.runs_frame()
    assert len(runs) == 2 * 50 and {"model", "seed", "trial", "latency", "replicate"} <= set(runs.columns)
    np.testing.assert_array_equal(runs["latency"], res.runs["latency"].ravel())
    again = spikenav.read_experiment(tmp_path / "e")
    assert again.path == res.path


def test_a_tuned_experiment_is_read_from_its_report_folder(small_tuned, tmp_path):
    out = tmp_path / "t"
    res = spikenav.experiment(small_tuned, out=out, seeds=1, trials=3, models=["rate"], progress=False)
    assert res.path == out / "report" / "summary.h5"
    assert spikenav.read_experiment(out).path == res.path
    assert spikenav.read_experiment(out / "summary.h5").path == res.path
    with pytest.raises(FileNotFoundError, match="no summary.h5"):
        spikenav.read_experiment(tmp_path)


def test_progress_is_one_line_per_stage_and_nothing_when_off(capfd):
    spikenav.run("rate", trials=3, progress=False)
    assert capfd.readouterr().err == ""
    spikenav.run("rate", trials=3, progress=True)
    lines = capfd.readouterr().err.splitlines()
    assert len(lines) == 2 and lines[0].startswith("rate seed 1: 3 trials") and "3/3 trials" in lines[1], lines
    assert "\r" not in "".join(lines)


def test_the_spikenav_command_comes_with_the_package():
    exe = __import__("pathlib").Path(sys.executable).with_name("spikenav")
    p = subprocess.run([str(exe), "--help"], capture_output=True, text=True, check=True)
    assert "experiment" in p.stdout and "validate" in p.stdout
    p = subprocess.run([str(exe), "run", "nosuch.toml"], capture_output=True, text=True)
    assert p.returncode == 2 and "nosuch.toml" in p.stderr


def test_every_model_experiment_and_protocol_file_ships_in_the_package(root):
    # python/spikenav/data/<kind>/NAME.toml links to <kind>/NAME.toml; a new file needs its link
    # (`cd python/spikenav/data/models && ln -s ../../../../models/NAME.toml .`).
    for kind, names in (("models", spikenav.models()), ("experiments", spikenav.experiments()),
                        ("protocols", spikenav.protocols())):
        assert sorted(p.stem for p in (root / kind).glob("*.toml")) == names, kind


def test_an_integer_key_takes_a_float_range_of_integral_values(tmp_path):
    # np.linspace gives floats; integral ones go to the library as integers.
    res = spikenav.experiment("rate", out=tmp_path / "r", seeds=1, trials=2, progress=False,
                              axes={"task.max_steps": np.linspace(100, 300, 3), "learning": {"gamma": range(0, 1)}})
    assert list(res.groups["point_label"]) == [f"task.max_steps={n} learning.gamma=0" for n in (100, 200, 300)]
    with pytest.raises(spikenav.ModelError, match="task.max_steps"):
        spikenav.experiment("rate", out=tmp_path / "s", seeds=1, trials=2, progress=False,
                            axes={"task.max_steps": [100.5]})


def test_every_writer_refuses_an_existing_out_before_any_work_unless_force(tmp_path):
    """The output rule in Python's terms: FileExistsError naming `force=True`, raised before the
    work (validate's takes 25-70 s, so a refusal within seconds is before it); force=True
    replaces the file with a complete one."""
    import time

    import h5py

    r = spikenav.run("rate", trials=2, progress=False)
    target = tmp_path / "r.h5"
    target.write_text("mine")
    with pytest.raises(FileExistsError, match="force=True"):
        r.save(target)
    assert target.read_text() == "mine"
    r.save(target, force=True)
    assert h5py.File(target, "r")["trials/latency"].shape == (2,)
    with pytest.raises(TypeError, match="force='yes': expected True or False"):
        r.save(target, force="yes")

    out = tmp_path / "p.h5"
    out.write_text("mine")
    with pytest.raises(FileExistsError, match="force=True"):
        spikenav.protocol("window", out=out)
    assert out.read_text() == "mine"
    spikenav.protocol("window", out=out, force=True)
    assert h5py.File(out, "r").attrs["attribute_digests"] is not None

    v = tmp_path / "v.h5"
    v.write_text("mine")
    t0 = time.monotonic()
    with pytest.raises(FileExistsError, match="force=True"):
        spikenav.validate(quick=True, out=v, progress=False)
    assert time.monotonic() - t0 < 5, "refused after the work"
    assert v.read_text() == "mine"
