"""The `spikenav` command installed with the Python package: the same command line as the
Rust binary (`spikenav run`, `experiment`, `merge`, …), run from the package's compiled core
(`spikenav._native`), so one build serves both.

Python's own handlers are put back to the defaults a command-line tool has: Ctrl-C ends the
process at once (files being written keep their `.tmp` names, as with the binary) and a closed
pipe ends it quietly (`spikenav layout | head`)."""

from __future__ import annotations

import signal
import sys


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    from . import _native  # noqa: PLC0415

    argv = ["spikenav", *sys.argv[1:]]
    sys.stdout.flush()
    raise SystemExit(_native.cli_main(argv))


if __name__ == "__main__":
    main()
