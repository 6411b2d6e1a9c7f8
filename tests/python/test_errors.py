"""Every error path: Python exceptions with the Rust messages, never a crash."""

import numpy as np
import pytest

import cbf_stack as cs
from conftest import FIXTURES, PANDA_Q0

PANDA = cs.Robot.panda()


def reach(**kw):
    keys = dict(gain=1.0, alpha=1.0, target=[0.5, 0.0, 0.4])
    keys.update(kw)
    return cs.ee_position("reach", **keys)


def controller(**kw):
    return cs.Controller(PANDA, [cs.joint_limits("limits", gain=1.0, alpha=5.0), reach()],
                         [["reach"]], **kw)


# --- tasks and controller arguments: the scenario checks, with the key named ---------------

@pytest.mark.parametrize("tasks, stack, kw, message", [
    ([reach(gain=-1.0)], [["reach"]], {}, "Controller: tasks[0].gain: must be a finite number > 0, got -1"),
    ([reach(alpha=float("nan"))], [["reach"]], {}, "tasks[0].alpha"),
    ([reach(target=[0.5, 0.0])], [["reach"]], {}, "tasks[0].target"),
    ([cs.joint_posture("p", gain=1.0, alpha=1.0, target=[0.0] * 6)], [["p"]], {}, "tasks[0].target"),
    ([cs.Task("no_such_kind", "x", gain=1.0, alpha=1.0)], [], {}, "no_such_kind"),
    ([cs.Task("ee_position", "x", gain=1.0, alpha=1.0, target=[0, 0, 1], colour=3)], [], {}, "colour"),
    ([cs.keep_set("b", gain=1.0, alpha=1.0, center=[0, 0, 0], radius=-1.0)], [], {}, "tasks[0].radius"),
    ([cs.Task("joint_limits", "l", gain=1.0, alpha=1.0, safety=False)], [], {},
     "Controller: tasks[0].safety: not a field of kind = joint_limits"),
    ([reach(), reach()], [["reach"]], {}, "reach"),  # duplicate names
    ([reach()], [["nobody"]], {}, "nobody"),
    ([cs.joint_limits("limits", gain=1.0, alpha=1.0), reach()], [["limits"]], {}, "limits"),
    ([reach()], [["reach"]], {"kappa": 1.0}, "kappa"),
    ([reach()], [["reach"]], {"l": 0.0}, "Controller: l: must be a finite number > 0, got 0"),
    ([reach()], [["reach"]], {"backend": "osqp"}, "osqp"),
    ([reach()], [["reach"]], {"insertion": "sideways"}, "sideways"),
    ([reach()], [["reach"]], {"switch": "teleport"}, "teleport"),
    ([reach()], [["reach"]], {"conflict_damping": "on"}, "conflict_damping"),
    ([reach()], [["reach"]], {"events": [{"t": 0.0, "kind": "remove", "task": "nobody"}]}, "nobody"),
    ([reach()], [["reach"]], {"events": [{"t": 0.0, "kind": "insert", "task": "reach"}]}, "reach"),
    ([reach()], [["reach"]], {"events": [{"t": 0.0, "kind": "jump"}]}, "unknown event kind"),
    ([reach()], [["reach"]], {"events": [{"kind": "remove", "task": "reach"}]}, "needs t"),
    ([reach()], [["reach"]], {"events": [{"t": 0.0, "kind": "remove", "task": "reach", "when": 1}]}, "unknown event key"),
    ([reach()], [["reach"]], {"events": [{"t": 0.0, "kind": "remove", "task": "reach", "profile": "cubic"}]}, "cubic"),
    ([cs.visual_point("v", gain=1.0, alpha=1.0, camera={"xyz": [0, 0, 0.05]}, point=[0.0, 0.0, 5.0], target=[0, 0])],
     [["v"]], {"q0": PANDA_Q0}, "tasks[0].point"),
])
def test_bad_controller_arguments_raise_value_error(tasks, stack, kw, message):
    with pytest.raises(ValueError) as e:
        cs.Controller(PANDA, tasks, stack, **kw)
    assert message in str(e.value)


def test_continuous_joint_has_no_joint_limits_task():
    robot = cs.Robot.from_urdf_file(FIXTURES / "exotic.urdf", "base", "tool")
    with pytest.raises(ValueError, match="not finite"):
        cs.Controller(robot, [cs.joint_limits("limits", gain=1.0, alpha=1.0)], [])


def test_bad_argument_types_raise_type_error():
    with pytest.raises(TypeError, match="tasks must be"):
        cs.Controller(PANDA, [42], [])
    with pytest.raises(TypeError, match="target"):
        cs.Controller(PANDA, [reach(target=object())], [["reach"]])
    with pytest.raises(TypeError, match="events must be dicts"):
        cs.Controller(PANDA, [reach()], [["reach"]], events=[("t", 0.0)])
    with pytest.raises(TypeError):
        cs.Controller(PANDA, [reach()], "reach")


# --- events and targets while running -----------------------------------------------------

def test_push_event_errors():
    c = controller()
    c.step(PANDA_Q0, 1.0)
    with pytest.raises(ValueError, match="before"):
        c.push_event("remove", 0.5, task="reach")
    with pytest.raises(ValueError, match="needs task"):
        c.push_event("remove", 2.0)
    with pytest.raises(ValueError, match="two task names"):
        c.push_event("swap", 2.0, tasks=["reach"])
    with pytest.raises(ValueError, match="nobody"):
        c.push_event("insert", 2.0, task="nobody")
    with pytest.raises(ValueError, match="limits"):
        c.push_event("remove", 2.0, task="limits")
    with pytest.raises(ValueError, match="unknown event kind"):
        c.push_event("replace", 2.0, task="reach")
    with pytest.raises(ValueError):
        c.push_event("remove", 2.0, task="reach", tau=-1.0)
    c.push_event("remove", 2.0, task="reach")  # nothing above changed the schedule
    with pytest.raises(ValueError, match="push events"):
        cs.Controller.from_scenario().push_event("remove", 40.0, task="visual")


def test_set_target_errors():
    c = controller()
    with pytest.raises(ValueError, match="nobody"):
        c.set_target("nobody", [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="limits"):
        c.set_target("limits", [0.0] * 7)
    with pytest.raises(ValueError, match="position has 2 entries, expected"):
        c.set_target("reach", [0.0, 0.0])
    with pytest.raises(ValueError, match="must be finite"):
        c.set_target("reach", [0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="velocity"):
        c.set_target("reach", [0.5, 0.0, 0.4], velocity=[1.0])
    moving = cs.Controller(PANDA, [reach(target={"kind": "ramp", "from": [0.5, 0, 0.4],
                                                "to": [0.6, 0, 0.4], "t0": 0.0, "t1": 1.0})],
                           [["reach"]])
    with pytest.raises(ValueError, match="function of time"):
        moving.set_target("reach", [0.5, 0.0, 0.4])
    with pytest.raises(ValueError, match="keeps the scenario's targets"):
        cs.Controller.from_scenario().set_target("position", [0.7, -0.2, 0.35])


# --- q, t and out: shape, dtype, contiguity, NaN -------------------------------------------

def test_q_checks():
    c = controller()
    q = np.array(PANDA_Q0)
    u = c.step(q, 0.0)
    assert u.dtype == np.float64 and u.shape == (7,) and u.flags.c_contiguous
    assert np.array_equal(c.step(list(PANDA_Q0), 0.0), c.step(tuple(PANDA_Q0), 0.0))
    with pytest.raises(ValueError, match=r"q\[2\] is NaN|q\[2\] is nan"):
        c.step(np.where(np.arange(7) == 2, np.nan, q), 0.0)
    with pytest.raises(ValueError, match="must be finite"):
        c.step(np.where(np.arange(7) == 0, np.inf, q), 0.0)
    with pytest.raises(ValueError, match="q has 6 entries, expected 7"):
        c.step(q[:6], 0.0)
    with pytest.raises(ValueError, match=r"q has shape \(1, 7\), expected \(7,\)"):
        c.step(q.reshape(1, 7), 0.0)
    with pytest.raises(ValueError, match=r"shape \(7, 2\)"):
        c.step(np.ones((7, 2)), 0.0)
    with pytest.raises(ValueError, match=r"shape \(\)"):
        c.step(np.array(1.0), 0.0)
    with pytest.raises(TypeError, match="dtype"):
        c.step(q.astype(np.float32), 0.0)
    with pytest.raises(TypeError, match="dtype <i8|dtype int64|dtype"):
        c.step(np.arange(7), 0.0)
    with pytest.raises(ValueError, match="not contiguous"):
        c.step(np.repeat(q, 2)[::2], 0.0)
    with pytest.raises(ValueError, match="not contiguous"):
        c.step(q[::-1], 0.0)
    with pytest.raises(TypeError, match="str"):
        c.step("0,0,0,0,0,0,0", 0.0)
    with pytest.raises(TypeError):
        c.step(None, 0.0)
    with pytest.raises(ValueError, match="t is NaN: must be finite"):
        c.step(q, float("nan"))
    # A read-only array is read in place too.
    frozen = q.copy()
    frozen.flags.writeable = False
    assert np.array_equal(controller().step(frozen, 0.0), u)  # a fresh controller: no warm start


def test_out_checks():
    c = controller()
    q = np.array(PANDA_Q0)
    out = np.full(7, np.nan)
    assert c.step(q, 0.0, out=out) is out
    assert np.array_equal(out, c.u)
    with pytest.raises(ValueError, match="out has 3 entries"):
        c.step(q, 0.0, out=np.zeros(3))
    with pytest.raises(ValueError, match="not contiguous"):
        c.step(q, 0.0, out=np.zeros(14)[::2])
    with pytest.raises(TypeError):
        c.step(q, 0.0, out=np.zeros(7, dtype=np.float32))


def test_kinematics_checks():
    with pytest.raises(ValueError, match="q has 3 entries, expected 7"):
        PANDA.fk([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="must be finite"):
        PANDA.jacobian([0.0] * 6 + [float("nan")])
    with pytest.raises(TypeError, match="dtype"):
        PANDA.fk(np.zeros(7, dtype=np.int32))


def test_urdf_errors():
    with pytest.raises(ValueError, match="no_such.urdf"):
        cs.Robot.from_urdf_file(FIXTURES / "no_such.urdf", "base", "tool")
    with pytest.raises(ValueError, match="nowhere"):
        cs.Robot.from_urdf_file(FIXTURES / "exotic.urdf", "base", "nowhere")
    for bad in sorted((FIXTURES / "malformed").glob("*.urdf")):
        with pytest.raises(ValueError):
            cs.Robot.from_urdf_file(bad, "base", "tip")
    with pytest.raises(ValueError):
        cs.Robot.from_urdf_string("<robot name='x'><link name='a'/>", "a", "a")


def test_scenario_errors(tmp_path):
    with pytest.raises(ValueError, match="not both"):
        cs.run_scenario(path="x.toml", name="paper-fig3")
    with pytest.raises(ValueError, match="embedded: paper-fig3"):
        cs.Controller.from_scenario(name="fig4")
    with pytest.raises(ValueError, match="missing.toml"):
        cs.run_scenario(path=str(tmp_path / "missing.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("dt = 0.001\nduration = -1.0\n")
    with pytest.raises(ValueError, match="bad.toml"):
        cs.Controller.from_scenario(path=str(bad))
    with pytest.raises(TypeError, match="unexpected keyword argument 'speed'"):
        cs.run_scenario(speed=2)
    with pytest.raises(ValueError, match="teleport"):
        cs.run_scenario(switch="teleport")
    with pytest.raises(ValueError, match="osqp"):
        cs.run_scenario(backend="osqp")
    from conftest import ROOT

    text = (ROOT / "crates" / "sim" / "scenarios" / "paper-fig3.toml").read_text()
    hqp = tmp_path / "hqp.toml"
    hqp.write_text(text.replace('switch = "rotate"', 'controller = "hqp"\nswitch = "rotate"'))
    c = cs.Controller.from_scenario(path=str(hqp))
    c.step(c.q0, 0.0)
    with pytest.raises(ValueError, match="hierarchy"):
        c.reports()


def test_failed_step_raises_runtime_error():
    # The observed point behind the camera at the step: the controller refuses the step.
    v = cs.visual_point("v", gain=1.0, alpha=1.0, camera={"xyz": [0, 0, 0.05]},
                        point=[0.0, 0.0, 5.0], target=[0, 0])
    c = cs.Controller(PANDA, [v], [["v"]])
    with pytest.raises(RuntimeError, match="control step at t = 0 s"):
        c.step(PANDA_Q0, 0.0)
