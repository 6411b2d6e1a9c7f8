"""The paper's experiment from Python: the same numbers as `cbf run`, bit for bit."""

import csv
import json
import subprocess

import numpy as np
import pytest

import cbf_stack as cs


def read_trace_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [row[i] for row in body] for i, name in enumerate(header)}


@pytest.fixture(scope="module")
def cli_run(cbf_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("cbf-run")
    subprocess.run(
        [cbf_bin, "run", "--no-plot", "--no-replay", "--no-timing", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return read_trace_csv(out / "trace.csv"), json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def py_run():
    return cs.run_scenario()


def test_trace_is_the_cli_trace_bit_for_bit(cli_run, py_run):
    cli_trace, _ = cli_run
    trace, _ = py_run
    assert list(trace) == list(cli_trace)
    assert len(trace["t"]) == 30001
    for name, column in trace.items():
        assert isinstance(column, np.ndarray) and column.ndim == 1, name
        if name == "solver_iterations":
            assert column.dtype == np.int64
            assert column.tolist() == [int(v) for v in cli_trace[name]], name
        elif name in ("solve_us", "step_us"):
            assert not column.any(), name  # timing=False: 0, as --no-timing
        else:
            expected = np.array([float(v) for v in cli_trace[name]])
            # Exact equality of every f64 (the CSV holds shortest round-trip decimals).
            assert np.array_equal(column, expected), name


def test_summary_is_the_cli_summary(cli_run, py_run):
    _, cli_summary = cli_run
    _, summary = py_run
    assert isinstance(summary, dict)
    assert summary == cli_summary


def test_from_scenario_steps_reproduce_the_run(py_run):
    trace, _ = py_run
    c = cs.Controller.from_scenario()
    assert c.task_names == ["limits", "visual", "position"]
    q = c.q0.copy()
    u_cols = [trace[f"u{j}"] for j in range(7)]
    q_cols = [trace[f"q{j}"] for j in range(7)]
    for k in range(c.steps):
        assert all(q[j] == q_cols[j][k] for j in range(7)), k
        u = c.step(q, k * c.dt)
        assert all(u[j] == u_cols[j][k] for j in range(7)), k
        q = q + c.dt * u


def test_hand_built_controller_is_the_scenario_controller():
    """The paper's tasks and schedule given as Python objects: the same commands as the
    scenario's controller (the live schedule reads the precomputed one's bits)."""
    tasks = [
        cs.joint_limits("limits", gain=1.0, alpha=5.0),
        cs.visual_point("visual", gain=1.0, alpha=1.0,
                        camera={"xyz": [0.0, 0.0, 0.05], "rpy": [0.0, 0.0, 0.0]},
                        point=[0.2, 0.4, 0.0], target=[0.0, 0.0]),
        cs.ee_position("position", gain=1.0, alpha=1.0, target=np.array([0.7, -0.2, 0.35])),
    ]
    events = [
        {"t": 0.0, "kind": "insert", "task": "visual"},
        {"t": 10.0, "kind": "insert", "task": "position"},
        {"t": 20.0, "kind": "swap", "tasks": ["visual", "position"], "tau": 1.0,
         "profile": "smoothstep"},
    ]
    mine = cs.Controller(cs.Robot.panda(), tasks, [], kappa=30.0, l=1000.0,
                         insertion="inert", switch="rotate", events=events)
    theirs = cs.Controller.from_scenario(name="paper-fig3")
    q = theirs.q0.copy()
    for k in range(0, 30001, 7):
        t = k * 0.001
        u = theirs.step(q, t)
        assert np.array_equal(mine.step(q, t), u), t
        q = q + 0.007 * u


def test_overrides_and_other_scenarios():
    trace, summary = cs.run_scenario(name="paper-fig3", switch="jump", backend="clarabel")
    assert summary["switch"] == "jump" and summary["backend"] == "clarabel"
    assert len(trace["t"]) == 30001
    assert "conflict" in cs.embedded_scenarios()
    trace, summary = cs.run_scenario(name="conflict")
    assert summary["scenario"] == "conflict"


def test_run_scenario_from_a_path(tmp_path):
    from conftest import ROOT

    path = ROOT / "crates" / "sim" / "scenarios" / "paper-fig3.toml"
    trace, summary = cs.run_scenario(path=str(path), controller="hqp")
    assert summary["controller"] == "hqp"
    c = cs.Controller.from_scenario(path=path)
    assert c.dof == 7
