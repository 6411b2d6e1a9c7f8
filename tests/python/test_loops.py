"""Pink-style control loops: a task-space target moved every step, on the Panda and on URDF
chains; kinematics against the built-in model."""

import math

import numpy as np
import pytest

import cbf_stack as cs
from conftest import FIXTURES, PANDA_Q0


def track(robot, q0, target_of, steps=3000, dt=0.002, limits=True, **kw):
    """Tracks target_of(t) with an ee_position task (under joint limits); returns the final
    position error (m), the largest joint-limit violation and the controller.

    The slack weight is high (l = 1e9): the slack of h = -|p - p_d|^2 is in units of dh/dt,
    which shrink with the error squared, so the paper's l = 1000 leaves a tracker centimetres
    behind a target moving at 0.1 m/s."""
    tasks = [cs.ee_position("reach", gain=1.0, alpha=10.0, target=target_of(0.0))]
    if limits:
        tasks.insert(0, cs.joint_limits("limits", gain=1.0, alpha=5.0))
    kw.setdefault("l", 1e9)
    c = cs.Controller(robot, tasks, [["reach"]], **kw)
    q = np.array(q0, dtype=float)
    u = np.zeros(robot.dof)
    worst = -math.inf
    for k in range(steps):
        t = k * dt
        c.set_target("reach", target_of(t), velocity=(target_of(t + 1e-6) - target_of(t)) / 1e-6)
        c.step(q, t, out=u)
        q += dt * u
        worst = max(worst, np.max(robot.lower_limits - q), np.max(q - robot.upper_limits))
    error = np.linalg.norm(robot.fk(q)[:3, 3] - target_of(steps * dt - dt))
    return error, worst, c


def test_panda_tracks_a_moving_target():
    robot = cs.Robot.panda()
    p0 = robot.fk(PANDA_Q0)[:3, 3]

    def target(t):
        return p0 + 0.1 * np.array([math.sin(t), 1.0 - math.cos(t), 0.0])

    error, worst, c = track(robot, PANDA_Q0, target)
    assert error < 1e-3, error
    assert worst < 0.0, worst
    reports = {r.name: r for r in c.reports()}
    assert set(reports) == {"limits", "reach"}
    assert reports["limits"].safety and not reports["reach"].safety
    assert reports["reach"].rho == 1.0
    assert reports["reach"].h.shape == (1,) and -1e-4 < reports["reach"].h[0] <= 0.0
    assert np.all(reports["limits"].h > 0)
    assert isinstance(reports["reach"].active, bool)


def test_urdf_panda_is_the_builtin_panda():
    builtin = cs.Robot.panda()
    from_file = cs.Robot.from_urdf_file(FIXTURES / "panda.urdf", "panda_link0", "panda_link8")
    text = (FIXTURES / "panda.urdf").read_text()
    from_string = cs.Robot.from_urdf_string(text, "panda_link0", "panda_link8")
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(builtin.lower_limits, builtin.upper_limits)
        for other in (from_file, from_string):
            assert np.allclose(other.fk(q), builtin.fk(q), atol=1e-12)
            assert np.allclose(other.jacobian(q), builtin.jacobian(q), atol=1e-12)
    assert from_file.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    assert (from_file.base_link, from_file.tip_link) == ("panda_link0", "panda_link8")
    assert not from_file.is_panda and builtin.is_panda


def test_jacobian_is_the_derivative_of_fk():
    robot = cs.Robot.from_urdf_file(str(FIXTURES / "exotic.urdf"), "base", "tool")
    q = np.linspace(0.1, 0.5, robot.dof)
    j = robot.jacobian(q)
    assert j.shape == (6, robot.dof) and j.dtype == np.float64
    h = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        fd = (robot.fk(q + dq)[:3, 3] - robot.fk(q - dq)[:3, 3]) / (2 * h)
        assert np.allclose(fd, j[:3, i], atol=1e-7)


def test_urdf_chain_tracks_a_moving_target():
    # A revolute, a prismatic, a continuous joint (no limits: no joint-limit task) and fixed ones.
    robot = cs.Robot.from_urdf_file(str(FIXTURES / "exotic.urdf"), "base", "tool")
    assert np.isinf(robot.lower_limits).any()
    q0 = np.array([0.3, 0.4, 0.1, 0.2, 0.3])[: robot.dof]
    p0 = robot.fk(q0)[:3, 3]

    def target(t):
        return p0 + 0.05 * np.array([math.sin(t), 0.0, 1.0 - math.cos(t)])

    for backend in ("active-set", "clarabel"):
        error, _, c = track(robot, q0, target, limits=False, backend=backend)
        assert error < 1e-3, (backend, error)
        assert c.task_names == ["reach"]


def test_posture_task_and_priorities_switched_live():
    robot = cs.Robot.panda()
    p0 = robot.fk(PANDA_Q0)[:3, 3]
    tasks = [
        cs.joint_limits("limits", gain=1.0, alpha=5.0),
        cs.ee_position("reach", gain=1.0, alpha=2.0, target=p0 + [0.3, 0.0, 0.0]),
        cs.joint_posture("rest", gain=1.0, alpha=2.0, target=PANDA_Q0),
    ]
    c = cs.Controller(robot, tasks, [["reach"], ["rest"]])
    q = np.array(PANDA_Q0)
    dt = 0.002
    for k in range(2500):
        if k == 1250:
            c.push_event("swap", k * dt, tasks=("reach", "rest"), tau=0.5)
        u = c.step(q, k * dt)
        q += dt * u
        if k == 1249:
            first = {r.name: r.h[0] for r in c.reports()}
    last = {r.name: r.h[0] for r in c.reports()}
    # On top, the reach task is the better met; after the swap the posture task is.
    assert first["reach"] > first["rest"] * 10 or first["reach"] > -1e-3
    assert last["rest"] > first["rest"]
    assert last["reach"] < first["reach"]


def test_keep_set_insert_remove_move():
    robot = cs.Robot.panda()
    p0 = robot.fk(PANDA_Q0)[:3, 3]
    tasks = [
        cs.keep_set("ball", gain=1.0, alpha=5.0, center=p0, radius=0.1),
        cs.ee_position("far", gain=1.0, alpha=1.0, target=p0 + [0.2, 0.0, 0.0]),
        cs.ee_position("near", gain=1.0, alpha=2.0, target=p0 + [0.05, 0.0, 0.0]),
    ]
    c = cs.Controller(robot, tasks, [["far"]])
    c.push_event("insert", 0.0, task="near", tau=0.0)
    c.push_event("move", 0.5, task="near", level=0, new_level=True, tau=0.2)
    c.push_event("remove", 1.0, task="far", tau=0.2, profile="quintic")
    q = np.array(PANDA_Q0)
    dt = 0.002
    for k in range(1500):
        q += dt * c.step(q, k * dt)
        assert np.linalg.norm(robot.fk(q)[:3, 3] - p0) <= 0.1 + 2e-3  # the ball holds, to Euler steps
    reports = {r.name: r for r in c.reports()}
    assert reports["far"].rho == 0.0 and reports["near"].rho == 1.0
    assert reports["near"].h[0] > -1e-3  # from -2.5e-3 (5 cm) at the start


def test_trajectory_targets_and_task_objects():
    t = cs.joint_posture("p", gain=1.0, alpha=1.0,
                         target={"kind": "sine", "center": PANDA_Q0, "amplitude": [0.1] * 7,
                                 "frequency": 0.5})
    assert t.kind == "joint_posture" and t.name == "p"
    assert "joint_posture('p'" in repr(t)
    c = cs.Controller(cs.Robot.panda(), [t], [["p"]])
    u = c.step(np.array(PANDA_Q0), 0.3)
    assert np.abs(u).max() > 0.0  # the posture is off the sine at t = 0.3 s
    # A generic Task with the keys of a scenario file, and a plain dict, are the same task.
    a = cs.Task("ee_position", "x", gain=1.0, alpha=1.0, target=[0.5, 0.0, 0.4])
    b = {"name": "x", "kind": "ee_position", "gain": np.float64(1.0), "alpha": 1.0,
         "target": np.array([0.5, 0.0, 0.4])}  # numpy values in a dict are read too
    ua = cs.Controller(cs.Robot.panda(), [a], [["x"]]).step(PANDA_Q0, 0.0)
    ub = cs.Controller(cs.Robot.panda(), [b], [["x"]]).step(PANDA_Q0, 0.0)
    assert np.array_equal(ua, ub)


def test_help_shows_math_and_units():
    assert "h = -gain |p - p_d(t)|^2" in cs.ee_position.__doc__ and "m^2" in cs.ee_position.__doc__
    assert "h_i = gain (q_i_max - q_i)(q_i - q_i_min)" in cs.joint_limits.__doc__
    assert "rad^2" in cs.joint_posture.__doc__
    assert "normalised image" in cs.visual_point.__doc__
    assert "radius^2 - |p - center|^2" in cs.keep_set.__doc__
    assert "kappa" in cs.Controller.__doc__ and "rad/s" in cs.Controller.step.__doc__
    assert "trace.csv" in cs.run_scenario.__doc__
