#!/usr/bin/env python3
"""Stage 6 of scripts/test.sh: every Rust test executable, the doc tests and pytest, as many
at a time as this process may use CPUs, the slowest first.

cargo runs test executables one after another, and most of spikenav's hold one test that runs
on one core: on two cores, one of them idled under each (`tests/validate_mutations.rs` alone is
a minute). Here each executable runs exactly as `cargo test` runs it (from the package root,
with `--include-ignored`), but in a pool of workers, the executables with the longest known
running time first so that none of them starts last; the order changes the wall time only,
never what runs. Each job's output is printed whole when it ends (never interleaved), with a
line naming it, its wall and CPU time (its own and its commands') and what is still running;
a line every 30 s while nothing ends, so the terminal is never silent. Every job runs even
when one fails; the script exits 1 if any did and names them. An interruption (Ctrl-C,
SIGTERM) stops every job's whole process group.

    scripts/test-pool.py PYTHON    (PYTHON: the venv's interpreter, which runs pytest)
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Started first, in this order (their running times on two idle cores: validate_mutations ≈ 80 s,
# pytest ≈ 60 s, the walk ≈ 55 s on two threads of its own, credit_profile ≈ 40 s,
# lateral_generalisation ≈ 25 s, then 12–18 s each); then everything else by name.
SLOW_FIRST = ["tests/validate_mutations.rs", "pytest", "tests/mutation_walk.rs", "tests/credit_profile.rs",
              "tests/lateral_generalisation.rs", "tests/validate_ceiling.rs", "tests/python_exports.rs",
              "tests/experiment_slurm.rs", "tests/runfile_h5py.rs"]
HEARTBEAT_S = 30


def say(msg: str) -> None:
    print(f"test.sh [6/7] {msg}", file=sys.stderr, flush=True)


def executables() -> list[tuple[str, list[str]]]:
    """(label, argv) of every test executable of the root package, built by cargo (its own
    progress on stderr) if it is not yet."""
    p = subprocess.run(["cargo", "test", "--release", "--no-run", "--message-format=json-render-diagnostics"],
                       cwd=ROOT, stdout=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit(p.returncode)
    jobs = []
    for line in p.stdout.splitlines():
        m = json.loads(line)
        if m.get("reason") != "compiler-artifact" or not m.get("executable") or not m["profile"]["test"]:
            continue
        kind, name = m["target"]["kind"][0], m["target"]["name"]
        label = {"lib": "src (the library's unit tests)", "bin": f"src/bin {name} (unit tests)"}.get(kind)
        label = label or f"tests/{name}.rs"
        args = ["--include-ignored"] + (["--nocapture"] if name == "mutation_walk" else [])
        jobs.append((label, [m["executable"], *args]))
    if not jobs:
        sys.exit("test-pool.py: cargo built no test executable")
    return jobs


def order(jobs):
    rank = {label: i for i, label in enumerate(SLOW_FIRST)}
    return sorted(jobs, key=lambda j: (rank.get(j[0], len(SLOW_FIRST)), j[0]))


def workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def main() -> int:
    py = sys.argv[1] if len(sys.argv) > 1 else sys.executable
    jobs = order(executables() + [("pytest", [py, "-m", "pytest", "-q"]),
                                  ("doc tests", ["cargo", "test", "--release", "--doc"])])
    n = workers()
    say(f"{len(jobs)} jobs (every test executable, the doc tests, pytest), {n} at a time, the slowest first")
    pending, running, failed = list(jobs), {}, []
    lock = threading.Condition()
    done = 0
    start = time.monotonic()

    def stop_all(*_):
        for proc, _, _ in list(running.values()):
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        sys.exit(130)

    signal.signal(signal.SIGINT, stop_all)
    signal.signal(signal.SIGTERM, stop_all)

    def watch(label, proc, out, t0):
        # wait4: the exit status and the CPU time of the job and every process it waited for
        # (the commands a test runs), reported beside the wall time.
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        cpu = usage.ru_utime + usage.ru_stime
        with lock:
            running.pop(label, None)
            lock.notify()
        out.seek(0)
        text = out.read().decode(errors="replace")
        out.close()
        with lock:
            nonlocal done
            done += 1
            ok = proc.returncode == 0
            if not ok:
                failed.append(label)
            sys.stdout.write(text)
            sys.stdout.flush()
            rest = ", ".join(running) or "nothing"
            verdict = "passed" if ok else f"FAILED (exit {proc.returncode})"
            say(f"{label} {verdict} in {time.monotonic() - t0:.0f} s, {cpu:.0f} CPU s ({done} of {len(jobs)} done; "
                f"running: {rest}) ({time.monotonic() - start:.0f} s)")

    threads = []
    with lock:
        while pending or running:
            while pending and len(running) < n:
                label, argv = pending.pop(0)
                out = tempfile.TemporaryFile()
                proc = subprocess.Popen(argv, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
                running[label] = (proc, out, time.monotonic())
                t = threading.Thread(target=watch, args=(label, proc, out, running[label][2]), daemon=True)
                t.start()
                threads.append(t)
            if not lock.wait(timeout=HEARTBEAT_S) and running:
                now = time.monotonic()
                say("running: " + ", ".join(f"{k} ({now - v[2]:.0f} s)" for k, v in running.items()))
    for t in threads:
        t.join()
    if failed:
        print(f"test.sh: failed: {', '.join(failed)} (their output above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
