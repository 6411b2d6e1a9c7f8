"""Type stubs of cbf_stack (docstrings: help(cbf_stack.NAME))."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Vector = Union[FloatArray, Sequence[float]]
PathLike = Union[str, "os.PathLike[str]"]
Trajectory = Mapping[str, Any]
Profile = Literal["linear", "smoothstep", "quintic"]

class Robot:
    @staticmethod
    def panda() -> Robot: ...
    @staticmethod
    def from_urdf_file(path: PathLike, base: str, tip: str) -> Robot: ...
    @staticmethod
    def from_urdf_string(xml: str, base: str, tip: str) -> Robot: ...
    @property
    def dof(self) -> int: ...
    @property
    def is_panda(self) -> bool: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def lower_limits(self) -> FloatArray: ...
    @property
    def upper_limits(self) -> FloatArray: ...
    @property
    def velocity_limits(self) -> FloatArray: ...
    def fk(self, q: Vector) -> FloatArray: ...
    def jacobian(self, q: Vector) -> FloatArray: ...

class Task:
    spec: Dict[str, Any]
    def __init__(self, kind: str, name: str, **keys: Any) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...

def joint_limits(name: str, *, gain: float, alpha: float) -> Task: ...
def joint_posture(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Union[Vector, Trajectory],
    safety: Optional[bool] = None,
) -> Task: ...
def ee_position(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Union[Vector, Trajectory],
    offset: Optional[Vector] = None,
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def visual_point(
    name: str,
    *,
    gain: float,
    alpha: float,
    camera: Mapping[str, Vector],
    point: Vector,
    target: Union[Vector, Trajectory],
    safety: Optional[bool] = None,
) -> Task: ...
def keep_set(
    name: str,
    *,
    gain: float,
    alpha: float,
    center: Vector,
    radius: float,
    offset: Optional[Vector] = None,
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def ee_orientation(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Union[Vector, Trajectory],
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def ee_pose(
    name: str,
    *,
    gain: float,
    alpha: float,
    target: Mapping[str, Union[Vector, Trajectory]],
    position_weight: Optional[float] = None,
    orientation_weight: Optional[float] = None,
    link: Optional[str] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def velocity_limits(
    name: str, *, scale: Optional[float] = None, max: Optional[Vector] = None
) -> Task: ...
def collision(
    name: str,
    *,
    gain: float,
    alpha: float,
    margin: Optional[float] = None,
    obstacles: Optional[Sequence[str]] = None,
    links: Optional[Sequence[str]] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def self_collision(
    name: str,
    *,
    gain: float,
    alpha: float,
    margin: Optional[float] = None,
    pairs: Optional[Sequence[Sequence[str]]] = None,
    safety: Optional[bool] = None,
) -> Task: ...
def field_of_view(
    name: str,
    *,
    gain: float,
    alpha: float,
    camera: Mapping[str, Vector],
    point: Vector,
    half_angle: float,
    safety: Optional[bool] = None,
) -> Task: ...

class TaskReport:
    @property
    def name(self) -> str: ...
    @property
    def safety(self) -> bool: ...
    @property
    def h(self) -> FloatArray: ...
    @property
    def slack(self) -> float: ...
    @property
    def rho(self) -> float: ...
    @property
    def active(self) -> bool: ...
    @property
    def slack_weight(self) -> float: ...

class Controller:
    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[Union[Task, Mapping[str, Any]]],
        stack: Sequence[Sequence[str]],
        *,
        kappa: float = 30.0,
        l: float = 1000.0,
        insertion: Literal["inert", "paper"] = "inert",
        backend: Optional[str] = None,
        switch: Literal["rotate", "linear", "jump"] = "rotate",
        conflict_damping: Union[None, Literal["off"], Mapping[str, float]] = None,
        events: Optional[Sequence[Mapping[str, Any]]] = None,
        q0: Optional[Vector] = None,
        obstacles: Optional[Sequence[Mapping[str, Any]]] = None,
        spheres: Union[None, Literal["panda"], Sequence[Mapping[str, Any]]] = None,
    ) -> None: ...
    @staticmethod
    def from_scenario(path: Optional[PathLike] = None, name: Optional[str] = None) -> Controller: ...
    def step(self, q: Vector, t: float, out: Optional[FloatArray] = None) -> FloatArray: ...
    def push_event(
        self,
        kind: Literal["insert", "remove", "swap", "move"],
        t: float,
        *,
        task: Optional[str] = None,
        tasks: Optional[Sequence[str]] = None,
        level: Optional[int] = None,
        new_level: bool = False,
        tau: float = 1.0,
        profile: Profile = "smoothstep",
    ) -> None: ...
    def set_target(self, task: str, position: Vector, velocity: Optional[Vector] = None) -> None: ...
    def reports(self) -> List[TaskReport]: ...
    @property
    def task_names(self) -> List[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def u(self) -> FloatArray: ...
    @property
    def q0(self) -> Optional[FloatArray]: ...
    @property
    def dt(self) -> Optional[float]: ...
    @property
    def steps(self) -> Optional[int]: ...

def run_scenario(
    path: Optional[PathLike] = None,
    name: Optional[str] = None,
    *,
    backend: Optional[str] = None,
    switch: Optional[Literal["rotate", "linear", "jump"]] = None,
    insertion: Optional[Literal["inert", "paper"]] = None,
    controller: Optional[Literal["slack", "hqp"]] = None,
    timing: bool = False,
) -> Tuple[Dict[str, npt.NDArray[Any]], Dict[str, Any]]: ...
def embedded_scenarios() -> List[str]: ...
def backends() -> List[str]: ...
