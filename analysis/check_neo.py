"""Check that spikenav.io.neo_spiketrains returns the run file's spikes: for each population,
over the whole run and over each given trial, the Neo SpikeTrains (one per node id) hold
exactly the spikes of /spikes/<population> in that window, in ms, inside [t_start, t_stop].

    python analysis/check_neo.py RUN.h5 [--trial K ...] [--complete]

Exit status 1 listing every disagreement.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import quantities as pq

from spikenav import io  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)


def check(run, pop, trial, bad):
    trains = io.neo_spiketrains(run, pop, trial)
    t, ids = io.trial_spikes(run, pop, trial)
    where = f"{pop}, trial {trial if trial is not None else 'all'}"
    if len(trains) != io.population_size(run["model"], pop):
        bad.append(f"{where}: {len(trains)} trains")
        return 0
    for k, st in enumerate(trains):
        got = st.rescale(pq.ms).magnitude
        if st.annotations["node_id"] != k or not np.array_equal(got, t[ids == k]):
            bad.append(f"{where}: train {k} differs from the run file")
            return 0
        if got.size and (got[0] < st.t_start.rescale(pq.ms).magnitude or got[-1] > st.t_stop.rescale(pq.ms).magnitude):
            bad.append(f"{where}: train {k} outside [t_start, t_stop]")
    return sum(len(s) for s in trains)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--trial", type=int, action="append", default=[])
    ap.add_argument("--complete", action="store_true",
                    help="the given trials are all the recorded ones: their trains must hold every spike")
    a = ap.parse_args(argv)
    run = io.load_run(a.run, spikes=True)
    bad: list[str] = []
    for pop in ("place_cells", "action_cells"):
        total = check(run, pop, None, bad)
        if total != len(run["spikes"][pop]["timestamps"]):
            bad.append(f"{pop}: {total} spikes in the whole-run trains, file has {len(run['spikes'][pop]['timestamps'])}")
        per_trial = [check(run, pop, k, bad) for k in a.trial]
        if a.complete and sum(per_trial) != total:
            bad.append(f"{pop}: the trial windows hold {sum(per_trial)} of the {total} spikes")
        print(f"{a.run}: {pop}: {total} spikes; per trial {per_trial}")
    for b in bad:
        print(f"{a.run}: {b}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
