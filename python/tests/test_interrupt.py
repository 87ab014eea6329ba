"""Ctrl-C stops every long call within a second, as KeyboardInterrupt (never a PanicException),
in a fresh process: run, experiment (the runs in flight keep their `.tmp` names, and
`resume=True` finishes the experiment with the results of a run never interrupted), validate
and protocol."""

import signal
import subprocess
import sys
import time

import h5py
import numpy as np

import spikenav

PROLOGUE = "import spikenav, sys, time\n"


def _interrupt(root, body: str, wait_s: float = 1.0, cwd=None, until=None):
    """Run `body` in a fresh Python (it prints 'ready' just before the long call and
    'interrupted' on KeyboardInterrupt); Ctrl-C it `wait_s` after 'ready', or, given `until`, as
    soon as `until()` is true (a state of the work, not a guess of how fast this machine is: a
    fast CI machine finished a 2-second guess's experiment before the signal). Returns (seconds
    from the signal to the exit, stdout, stderr)."""
    code = PROLOGUE + body
    # A shell without job control starts background commands with SIGINT ignored, and Python
    # then installs no KeyboardInterrupt handler: the child gets the default action back, so
    # the test is about Ctrl-C whatever this process inherited.
    p = subprocess.Popen([sys.executable, "-c", code], cwd=cwd or root, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert p.stdout.readline().strip() == "ready"
    if until is None:
        time.sleep(wait_s)
    else:
        deadline = time.monotonic() + 120
        while not until() and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
    assert p.poll() is None, "the call ended before Ctrl-C: make it longer"
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    dt = time.monotonic() - t0
    assert "PanicException" not in err and "panicked" not in err, err
    return dt, out, err


def _entries(folder):
    try:
        return list(folder.iterdir())
    except FileNotFoundError:
        return []


CATCH = "except KeyboardInterrupt:\n    print('interrupted', flush=True)\n"


def test_ctrl_c_stops_a_run_within_a_second(root):
    dt, out, _ = _interrupt(root, "m = spikenav.load_model('spiking')\nprint('ready', flush=True)\ntry:\n"
                                  "    spikenav.run(m, trials=10000, progress=False)\n" + CATCH)
    assert "interrupted" in out
    assert dt < 1.0, f"the run stopped {dt:.2f} s after Ctrl-C"


def test_ctrl_c_stops_a_protocol_within_a_second_without_a_panic(root):
    # A long protocol (1600 synapses, 20 000 pairings: ≈ 5 s), the first numpy array of the
    # process still to come (where the capsule panic was).
    dt, out, err = _interrupt(root, "print('ready', flush=True)\ntry:\n"
                                    "    spikenav.protocol('window', n_pre=40, n_post=40, duration_ms=3.0e6,"
                                    " record_dt_ms=1.0e5, pairing={'n': 20000, 'rate_hz': 10.0})\n" + CATCH,
                              wait_s=0.5)
    assert "interrupted" in out, err
    assert dt < 1.0, f"protocol returned {dt:.2f} s after Ctrl-C"


def test_ctrl_c_stops_validate_within_a_second(root):
    dt, out, err = _interrupt(root, "print('ready', flush=True)\ntry:\n"
                                    "    spikenav.validate(quick=True, progress=False)\n"
                                    "    print('returned normally', flush=True)\n" + CATCH)
    assert "interrupted" in out and "returned normally" not in out, (out, err)
    assert dt < 1.0, f"validate returned {dt:.2f} s after Ctrl-C"


def test_ctrl_c_stops_the_runs_in_flight_of_an_experiment_and_resume_finishes_it(root, tmp_path):
    out_dir = tmp_path / "exp"
    runs = out_dir / "runs"
    args = "seeds=4, trials=300, models=['spiking'], jobs=2, progress=False"
    dt, out, err = _interrupt(root, "print('ready', flush=True)\ntry:\n"
                                    f"    spikenav.experiment('fig2', out={str(out_dir)!r}, {args})\n"
                                    "    print('returned normally', flush=True)\n" + CATCH,
                              until=lambda: any(".tmp" in p.name for p in _entries(runs)))
    assert "interrupted" in out and "returned normally" not in out, (out, err)
    assert dt < 1.0, f"experiment returned {dt:.2f} s after Ctrl-C"
    tmp = sorted(p.name for p in runs.iterdir() if ".tmp" in p.name)
    done = sorted(p.name for p in runs.glob("*.h5"))
    assert tmp, f"no run was in flight: {sorted(p.name for p in runs.iterdir())}"
    assert len(done) < 4, "every run finished: Ctrl-C did not stop the runs in flight"
    resumed = spikenav.experiment("fig2", out=out_dir, resume=True, seeds=4, trials=300, models=["spiking"],
                                  jobs=2, progress=False)
    fresh = spikenav.experiment("fig2", out=tmp_path / "fresh", seeds=4, trials=300, models=["spiking"], jobs=2,
                                progress=False)
    with h5py.File(resumed.path) as a, h5py.File(fresh.path) as b:
        assert np.array_equal(a["runs/latency"][()], b["runs/latency"][()])
