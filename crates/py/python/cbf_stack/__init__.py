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
    "ee_orientation",
    "ee_pose",
    "velocity_limits",
    "collision",
    "self_collision",
    "field_of_view",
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
    :func:`ee_position`, :func:`visual_point`, :func:`keep_set`, :func:`ee_orientation`,
    :func:`ee_pose`, :func:`velocity_limits`, :func:`collision`, :func:`self_collision` and
    :func:`field_of_view` build each kind with its keys spelled out; ``Task`` takes any kind the
    scenario files know.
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
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task:
    """A link's position: ``h = -gain |p - p_d(t)|^2``, m^2; soft unless ``safety=True``.

    ``p`` is the point ``offset`` (m, in the frame of ``link``; default its origin) in the base
    frame; ``link``: any link of the chain (default the tip); ``target``: ``p_d``, m, base
    frame, 3 values or a trajectory (see :func:`joint_posture`), settable between steps with
    :meth:`Controller.set_target`. ``alpha``: 1/s.
    """
    return Task(
        "ee_position",
        name,
        gain=gain,
        alpha=alpha,
        target=target,
        offset=offset,
        link=link,
        safety=safety,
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
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task:
    """Keep a point of a link inside a ball: ``h = gain (radius^2 - |p - center|^2)``, m^2;
    safety-critical unless ``safety=False``.

    ``center``: m, base frame; ``radius``: m; ``offset``: the controlled point, m, in the frame
    of ``link`` (any link of the chain, default the tip). ``alpha``: 1/s.
    """
    return Task(
        "keep_set",
        name,
        gain=gain,
        alpha=alpha,
        center=center,
        radius=radius,
        offset=offset,
        link=link,
        safety=safety,
    )


def ee_orientation(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Any,
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task:
    """A link's orientation: ``h = -gain theta^2``, rad^2; soft unless ``safety=True``.

    ``theta`` in ``[0, pi]`` is the angle of ``R_d^T R``, ``R`` the orientation of ``link`` (any
    link of the chain, default the tip) in the base frame; ``target``: ``R_d`` as ``[roll,
    pitch, yaw]``, rad, base frame (URDF convention ``R_d = Rz(yaw) Ry(pitch) Rx(roll)``), or a
    trajectory of them (their rates give the target's angular velocity). A constant target is
    settable between steps with :meth:`Controller.set_target` (3 angles, rad; ``velocity``
    their rates, rad/s). ``alpha``: 1/s.
    """
    return Task(
        "ee_orientation", name, gain=gain, alpha=alpha, target=target, link=link, safety=safety
    )


def ee_pose(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Dict[str, Any],
    position_weight: Optional[float] = None,
    orientation_weight: Optional[float] = None,
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task:
    """A link's pose (pink's FrameTask as one barrier with one slack):
    ``h = -gain (w_p |p - p_d|^2 + w_R theta^2)``, dimensionless; soft unless ``safety=True``.

    ``p``, ``R``: the origin (m) and orientation of ``link`` (any link of the chain, default the
    tip), base frame; ``theta`` the angle of ``R_d^T R`` as in :func:`ee_orientation`.
    ``target``: ``{"xyz": [x, y, z], "rpy": [roll, pitch, yaw]}`` (m; rad, ``R_d = Rz(yaw)
    Ry(pitch) Rx(roll)``; base frame), each a constant or a trajectory. ``position_weight``
    ``w_p`` > 0, 1/m^2, and ``orientation_weight`` ``w_R`` > 0, 1/rad^2 (default 1 each).
    With both constant, the target is settable between steps with
    :meth:`Controller.set_target` (6 values: xyz, m, then rpy, rad). ``alpha``: 1/s.
    """
    return Task(
        "ee_pose",
        name,
        gain=gain,
        alpha=alpha,
        target=target,
        position_weight=position_weight,
        orientation_weight=orientation_weight,
        link=link,
        safety=safety,
    )


def velocity_limits(
    name: str, *, scale: Optional[float] = None, max: Optional[Sequence[float]] = None
) -> Task:
    """Joint velocity limits as hard bounds of the QP: ``|u_i| <= scale max_i``, rad/s (m/s for
    a prismatic joint). No barrier: no ``gain``, ``alpha`` or ``safety``; always enforced.

    ``max``: one value > 0 per joint, rad/s (default the robot's: the URDF's ``<limit
    velocity>``, the built-in Panda's data sheet, 2.175 rad/s for joints 1 to 4 and 2.61 for 5
    to 7); ``scale`` in ``(0, 1]`` (default 1). Its ``h`` in :meth:`Controller.reports` (and
    the trace) is the smallest margin ``min_i (scale max_i - |u_i|)``, rad/s. One per
    controller. Every QP stays feasible with the joint limits: ``u = 0`` meets both while ``q``
    is inside its limits (docs/method.md#input-limits).
    """
    return Task("velocity_limits", name, scale=scale, max=max)


def collision(
    name: str,
    *,
    gain: float,
    alpha: float,
    margin: Optional[float] = None,
    obstacles: Optional[Sequence[str]] = None,
    links: Optional[Sequence[str]] = None,
    safety: Optional[bool] = None,
) -> Task:
    """Collision barriers between the robot's spheres and the obstacles, one row per (sphere,
    obstacle) pair: ``h = gain (d - margin)``, m; safety-critical unless ``safety=False``.

    ``d = |c_i - c_o| - r_i - r_o`` for a sphere obstacle, ``d = normal . c_i - offset - r_i``
    for a plane (base frame, m); the robot's spheres are the ``spheres=`` and the obstacles the
    ``obstacles=`` of :class:`Controller` (both needed). ``margin`` >= 0, m (default 0);
    ``obstacles``: the obstacles' names (default all); ``links``: the links whose spheres take
    part (default all). ``alpha``: 1/s.
    """
    return Task(
        "collision",
        name,
        gain=gain,
        alpha=alpha,
        margin=margin,
        obstacles=obstacles,
        links=links,
        safety=safety,
    )


def self_collision(
    name: str,
    *,
    gain: float,
    alpha: float,
    margin: Optional[float] = None,
    pairs: Optional[Sequence[Sequence[str]]] = None,
    safety: Optional[bool] = None,
) -> Task:
    """Self-collision barriers between the robot's own spheres, one row per pair:
    ``h = gain (|c_i - c_j| - r_i - r_j - margin)``, m; safety-critical unless ``safety=False``.

    The spheres are the ``spheres=`` of :class:`Controller`. ``pairs``: ``[[link_a, link_b],
    ...]``, the pairs of spheres on those links (default every pair of spheres on links at least
    two joints apart); ``margin`` >= 0, m (default 0). ``alpha``: 1/s.
    """
    return Task(
        "self_collision", name, gain=gain, alpha=alpha, margin=margin, pairs=pairs, safety=safety
    )


def field_of_view(
    name: str,
    *,
    gain: float,
    alpha: float,
    camera: Dict[str, Sequence[float]],
    point: Sequence[float],
    half_angle: float,
    safety: Optional[bool] = None,
) -> Task:
    """Keep a world point in a camera's cone of view:
    ``h = gain (cos(angle(z_c, point - c)) - cos(half_angle))``, dimensionless; safety-critical
    unless ``safety=False``.

    ``camera``: ``{"xyz": [..], "rpy": [..]}``, its pose in the tip frame (m, rad), ``z_c`` its
    optical axis and ``c`` its origin, as for :func:`visual_point`; ``point``: m, base frame;
    ``half_angle``: the cone's half-angle, rad, in ``(0, pi)``. ``alpha``: 1/s.
    """
    return Task(
        "field_of_view",
        name,
        gain=gain,
        alpha=alpha,
        camera=camera,
        point=point,
        half_angle=half_angle,
        safety=safety,
    )


Controller = _cbf_stack.Controller
run_scenario = _cbf_stack.run_scenario
