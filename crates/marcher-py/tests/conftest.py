"""Shared fixtures: the repository's scenes and the `marcher` command to compare with."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def marcher_bin() -> Path:
    """The `marcher` binary: $MARCHER_BIN, or the workspace's debug build (built if absent)."""
    if "MARCHER_BIN" in os.environ:
        return Path(os.environ["MARCHER_BIN"])
    path = ROOT / "target" / "debug" / "marcher"
    if not path.exists():
        subprocess.run(["cargo", "build", "-q", "-p", "marcher-cli"], cwd=ROOT, check=True)
    return path


@pytest.fixture(scope="session")
def julia_path(root) -> Path:
    return root / "scenes" / "julia.toml"
