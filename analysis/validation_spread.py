#!/usr/bin/env python3
"""Spread of the validation figures over base seeds (how src/validate/tolerances.rs was set).

    for s in 1 2 3 4 5 2003; do spikenav validate --quick --seed $s --out v$s.h5; done
    validation_spread.py v*.h5

Prints, per judged figure of /validation, its mean, s.d. (n − 1), min and max over the files and
the value of each file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", type=Path, nargs="+")
    a = ap.parse_args(argv)
    values: dict[str, list[float]] = {}
    for path in a.files:
        with h5py.File(path, "r") as f:
            v = f["validation"]
            for k in v.attrs:
                x = v.attrs[k]
                if np.ndim(x) == 0 and np.issubdtype(np.asarray(x).dtype, np.floating):
                    values.setdefault(k, []).append(float(x))
    print(f"{len(a.files)} files: {' '.join(p.name for p in a.files)}")
    for k, xs in values.items():
        x = np.asarray(xs)
        sd = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
        each = " ".join(f"{y:.4g}" for y in x)
        print(f"{k:44s} mean {x.mean():10.4f}  sd {sd:8.4f}  min {x.min():10.4f}  max {x.max():10.4f}  [{each}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
