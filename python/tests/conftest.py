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


@pytest.fixture
def small_tuned(tmp_path) -> Path:
    """`experiments/tau_sweep.toml` (a tuned experiment: `[tune]`) with its selection and
    held-back stages at 2 seeds each instead of 8 and 20, in a root of its own beside a link
    to the real models (an experiment names its models relative to its folder's parent): the
    same stages, axes and candidates at a tenth of the runs, for tests of how the front ends
    run and read a tuned experiment rather than of what it finds."""
    text = (ROOT / "experiments" / "tau_sweep.toml").read_text()
    for key, n in (("selection_seeds", 2), ("holdout_seeds", 2)):
        lines = [line for line in text.splitlines() if line.split("=")[0].strip() == key]
        assert len(lines) == 1, f"tau_sweep.toml has no single `{key} = …` line"
        text = text.replace(lines[0], f"{key} = {n}")
    (tmp_path / "experiments").mkdir()
    (tmp_path / "models").symlink_to(ROOT / "models")
    path = tmp_path / "experiments" / "tau_sweep.toml"
    path.write_text(text)
    return path
