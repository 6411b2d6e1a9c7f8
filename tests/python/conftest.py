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


def read_trace_csv(path):
    """A trace.csv as a dict of columns of strings, keyed by the header."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [row[i] for row in body] for i, name in enumerate(header)}


def cli_run(cbf_bin, out, *args):
    """`cbf run ARGS --no-plot --no-replay --no-timing --out OUT`: (trace columns, summary)."""
    import json

    subprocess.run([cbf_bin, "run", *args, "--no-plot", "--no-replay", "--no-timing",
                    "--out", str(out)], check=True, capture_output=True)
    return read_trace_csv(out / "trace.csv"), json.loads((out / "summary.json").read_text())
