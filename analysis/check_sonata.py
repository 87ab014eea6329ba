"""Read a run file's spikes with libsonata (the SONATA reference reader) and check that it
sees what h5py sees: both populations, the `by_time` sorting, the same spikes.

    python analysis/check_sonata.py RUN.h5

Exit status 1 with a message on any disagreement. libsonata refuses string `sorting`
attributes and timestamps without `units`, so passing this is the interoperability test.
"""
import sys

import h5py
import libsonata
import numpy as np


def main(path: str) -> int:
    reader = libsonata.SpikeReader(path)
    names = sorted(reader.get_population_names())
    if names != ["action_cells", "place_cells"]:
        print(f"{path}: libsonata sees populations {names}", file=sys.stderr)
        return 1
    with h5py.File(path, "r") as f:
        for name in names:
            pop = reader[name]
            if str(pop.sorting) != "by_time":
                print(f"{path}: {name}: libsonata reads sorting {pop.sorting}", file=sys.stderr)
                return 1
            got = pop.get()
            ids = np.array([s[0] for s in got], dtype=np.uint64)
            times = np.array([s[1] for s in got], dtype=np.float64)
            want_t = f[f"spikes/{name}/timestamps"][:]
            want_id = f[f"spikes/{name}/node_ids"][:]
            if len(got) != len(want_t) or not (np.array_equal(times, want_t) and np.array_equal(ids, want_id)):
                print(f"{path}: {name}: libsonata and h5py disagree ({len(got)} vs {len(want_t)} spikes)",
                      file=sys.stderr)
                return 1
            print(f"{path}: {name}: {len(got)} spikes, sorting {pop.sorting}: ok")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
