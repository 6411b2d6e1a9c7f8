"""cbf_stack: multi-task control of robot arms with control barrier functions and priorities.

The controller of Notomista et al., *A Set-Theoretic Approach to Multi-Task Execution and
Prioritization* (ICRA 2020), in Rust, driven from Python: every task is a control barrier
function ``h``; one small QP per step gives the joint velocities ``u``; priorities between the
tasks' slacks switch and tasks enter and leave without a jump in ``u``.

Units: joint values rad (m for a prismatic joint), joint velocities rad/s, positions m, times s.

    import numpy as np, cbf_stack as cs
    robot = cs.Robot.panda()
    tasks = [cs.joint_limits("limits", gain=1.0, alpha=5.0),
             cs.ee_position("reach", gain=1.0, alpha=1.0, target=[0.5, 0.0, 0.4])]
    controller = cs.Controller(robot, tasks, [["reach"]])
    u = controller.step(q, t)          # q: float64 array of robot.dof entries

Tasks are built with the keys of a scenario file's ``[[tasks]]`` entries (docs/scenarios.md) and
checked by the same code, so their errors read as the ``cbf`` program's. Bad input raises
``ValueError`` (``TypeError`` for an argument of the wrong type), a failed control step
``RuntimeError``; the message is the Rust library's.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence

from . import _cbf_stack
from ._cbf_stack import Robot, TaskReport, backends, embedded_scenarios

__all__ = [
    "Robot",
    "Task",
    "Controller",
    "TaskReport",
    "joint_limits",
    "joint_posture",
    "ee_position",
    "visual_point",
    "keep_set",
    "run_scenario",
    "embedded_scenarios",
    "backends",
]


def _plain(value: Any) -> Any:
    """Numpy arrays and scalars as lists and floats, recursively (the scenario's values)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class Task:
    """A task as a scenario file's ``[[tasks]]`` entry: ``Task(kind, name, gain=..., alpha=..., ...)``.

    The keyword arguments are the entry's keys (docs/scenarios.md), checked when a
    :class:`Controller` is built. The functions :func:`joint_limits`, :func:`joint_posture`,
    :func:`ee_position`, :func:`visual_point` and :func:`keep_set` build each kind with its keys
    spelled out; ``Task`` takes any kind the scenario files know.
    """

    def __init__(self, kind: str, name: str, **keys: Any) -> None:
        spec = {"name": name, "kind": kind}
        spec.update({k: _plain(v) for k, v in keys.items() if v is not None})
        self.spec: Dict[str, Any] = spec

    @property
    def name(self) -> str:
        """The task's name (the stack and the trace use it)."""
        return self.spec["name"]

    @property
    def kind(self) -> str:
        """The task kind, as scenario files spell it."""
        return self.spec["kind"]

    def __repr__(self) -> str:
        keys = ", ".join(f"{k}={v!r}" for k, v in self.spec.items() if k not in ("name", "kind"))
        return f"{self.kind}({self.name!r}, {keys})"


def joint_limits(name: str, *, gain: float, alpha: float) -> Task:
    """The chain's joint limits: ``h_i = gain (q_i_max - q_i)(q_i - q_i_min)``, rad^2, one row
    per joint; always safety-critical (every joint needs finite limits).

    ``gain`` > 0 scales ``h``; ``alpha`` > 0 (1/s) is the slope of the class-K function
    ``gamma(h) = alpha h`` of the row ``dh/dt >= -alpha h``.
    """
    return Task("joint_limits", name, gain=gain, alpha=alpha)


def joint_posture(
    name: str, *, gain: float, alpha: float, target: Any, safety: Optional[bool] = None
) -> Task:
    """A joint posture: ``h = -gain |q - q_d(t)|^2``, rad^2; soft unless ``safety=True``.

    ``target``: ``q_d``, rad, one value per joint, or a trajectory as in scenario files
    (``{"kind": "ramp", "from": .., "to": .., "t0": .., "t1": ..}`` or ``{"kind": "sine",
    "center": .., "amplitude": .., "frequency": .., "phase": ..}``). A constant target can be
    changed between steps with :meth:`Controller.set_target`. ``alpha``: 1/s.
    """
    return Task("joint_posture", name, gain=gain, alpha=alpha, target=target, safety=safety)


def ee_position(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Any,
    offset: Optional[Sequence[float]] = None,
    safety: Optional[bool] = None,
) -> Task:
    """The tip's position: ``h = -gain |p - p_d(t)|^2``, m^2; soft unless ``safety=True``.

    ``p`` is the point ``offset`` (m, tip frame; default the tip origin) in the base frame;
    ``target``: ``p_d``, m, base frame, 3 values or a trajectory (see :func:`joint_posture`),
    settable between steps with :meth:`Controller.set_target`. ``alpha``: 1/s.
    """
    return Task(
        "ee_position", name, gain=gain, alpha=alpha, target=target, offset=offset, safety=safety
    )


def visual_point(
    name: str,
    *,
    gain: float,
    alpha: float,
    camera: Dict[str, Sequence[float]],
    point: Sequence[float],
    target: Any,
    safety: Optional[bool] = None,
) -> Task:
    """A world point seen by a camera on the tip: ``h = -gain |s - s_d|^2``, in normalised
    image units squared; soft unless ``safety=True``.

    ``camera``: ``{"xyz": [..], "rpy": [..]}``, the camera's pose in the tip frame (m; roll,
    pitch, yaw in rad, default 0), looking along its z axis; ``point``: the observed point, m,
    base frame; ``target``: ``s_d``, 2 normalised image coordinates (``[0, 0]`` is the image
    centre), or a trajectory. ``alpha``: 1/s. The point must be in front of the camera at the
    ``q0`` given to :class:`Controller` (if one is).
    """
    return Task(
        "visual_point",
        name,
        gain=gain,
        alpha=alpha,
        camera=camera,
        point=point,
        target=target,
        safety=safety,
    )


def keep_set(
    name: str,
    *,
    gain: float,
    alpha: float,
    center: Sequence[float],
    radius: float,
    offset: Optional[Sequence[float]] = None,
    safety: Optional[bool] = None,
) -> Task:
    """Keep the tip inside a ball: ``h = gain (radius^2 - |p - center|^2)``, m^2;
    safety-critical unless ``safety=False``.

    ``center``: m, base frame; ``radius``: m; ``offset``: the controlled point, m, tip frame.
    ``alpha``: 1/s.
    """
    return Task(
        "keep_set",
        name,
        gain=gain,
        alpha=alpha,
        center=center,
        radius=radius,
        offset=offset,
        safety=safety,
    )


Controller = _cbf_stack.Controller
run_scenario = _cbf_stack.run_scenario
