"""Moved: the run-file helpers are `spikenav.io` in the Python package (`import spikenav`,
built into .venv by scripts/ensure-venv.sh). This shim keeps `import spikenav_io` working for
scripts outside this repository."""

from spikenav.io import *  # noqa: F401,F403
from spikenav.io import __doc__ as _doc  # noqa: F401
