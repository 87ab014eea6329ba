"""A run through Python and through the command line (same model, seed and options: spiking,
with spikes, shadow and synapse monitors) give bit-identical run files: every dataset (values,
dtype, shape) and every attribute. The run file stores no timestamp; the one exempt attribute is
`/@git_revision` (with `/@attribute_digests`, which digests it), the provenance of each build (the binary and the Python extension are built
separately, and a build from an edited tree says `-dirty`): present in both, not compared."""

import subprocess

import h5py
import numpy as np

import spikenav

SEED, TRIALS = 3, 3
SETS = {"task.max_steps": 150, "recording.map_trials": [2]}


def _items(f: h5py.File) -> dict:
    """path -> ("dataset", dtype, shape, bytes) or ("group",), plus path@attr -> value bytes."""
    out = {}

    def attrs(path, obj):
        for k, v in obj.attrs.items():
            a = np.asarray(v)
            out[f"{path}@{k}"] = (str(obj.attrs.get_id(k).dtype), a.shape, a.tobytes() if a.dtype.kind != "O" else repr(v))

    attrs("/", f)

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            a = obj[()]
            out[name] = ("dataset", str(obj.dtype), obj.shape, np.asarray(a).tobytes())
        else:
            out[name] = ("group",)
        attrs(name, obj)

    f.visititems(visit)
    return out


def test_python_and_cli_write_the_same_run_file(root, cli, tmp_path):
    a, b = tmp_path / "cli.h5", tmp_path / "python.h5"
    sets = [f"--set={k}={spikenav._toml_value(v)}" for k, v in SETS.items()]
    subprocess.run(
        [str(cli), "run", "models/spiking.toml", "--seed", str(SEED), "--trials", str(TRIALS), "--shadow",
         "--record-spikes", "1,3", "--record-synapses", "strongest:4,field", "--out", str(a), *sets],
        cwd=root, check=True, capture_output=True,
    )
    model = spikenav.load_model(root / "models/spiking.toml", **SETS)
    r = spikenav.run(model, seed=SEED, trials=TRIALS, shadow=True, record_spikes=[1, 3],
                     record_synapses="strongest:4,field", progress=False)
    r.save(b)
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        ia, ib = _items(fa), _items(fb)
    assert sorted(ia) == sorted(ib), f"names differ: {set(ia) ^ set(ib)}"
    assert "/@git_revision" in ia and "/@git_revision" in ib
    # /@attribute_digests is derived from the attributes, /@git_revision's among them, so it
    # differs with it; every attribute it digests is compared here one by one.
    differ = [k for k in ia if ia[k] != ib[k] and k not in ("/@git_revision", "/@attribute_digests")]
    assert not differ, f"differ: {differ}"
    # The run really has what the test claims to compare.
    for name in ("spikes/action_cells/timestamps", "shadow/corr_tag_trace", "synapses/tag_field",
                 "navigation_map/trial_2/angle_rad"):
        assert ia[name][0] == "dataset" and len(ia[name][3]) > 0, name


def test_memory_and_file_read_alike(root, tmp_path):
    model = spikenav.load_model(root / "models/spiking.toml", **SETS)
    r = spikenav.run(model, seed=SEED, trials=2, record_spikes="all", progress=False)
    back = spikenav.read_run(r.save(tmp_path / "r.h5"))
    assert sorted(r.datasets) == sorted(back.datasets)
    for k, v in r.datasets.items():
        w = back.datasets[k]
        assert v.dtype == w.dtype and v.shape == w.shape and v.tobytes() == w.tobytes(), k
    with h5py.File(tmp_path / "r.h5", "r") as f:
        for k, v in r.datasets.items():
            assert np.asarray(f[k][()]).tobytes() == v.tobytes(), k
