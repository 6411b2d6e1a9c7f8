"""Shared fixtures: the repository root, the `cbf` binary, the URDF fixtures."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "crates" / "robot-kin" / "tests" / "fixtures"
PANDA_Q0 = [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966,
            0.7853981633974483]


@pytest.fixture(scope="session")
def cbf_bin():
    """The `cbf` program: $CBF_BIN, else built with cargo (dev profile, as the tests)."""
    path = os.environ.get("CBF_BIN")
    if path:
        return path
    subprocess.run(["cargo", "build", "-q", "-p", "sim", "--bin", "cbf"], cwd=ROOT, check=True)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return str(target / "debug" / "cbf")
