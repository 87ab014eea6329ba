"""Shared fixtures: the repository root and the command-line binary the package is compared
with (cargo's release build, or $SPIKENAV_BIN)."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    path = Path(os.environ.get("SPIKENAV_BIN", ROOT / "target" / "release" / "spikenav"))
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "spikenav"], cwd=ROOT, check=True)
    return path
