"""The task kinds of issue 16 from Python (ee_orientation, ee_pose, velocity_limits, collision,
self_collision, field_of_view, `link`), obstacles and robot spheres: the same numbers as `cbf run`
bit for bit, hand-built controllers equal to the embedded scenarios', the limits held, targets
set live, and the error paths."""

import math

import numpy as np
import pytest

import cbf_stack as cs
from conftest import FIXTURES, PANDA_Q0, cli_run

PANDA = cs.Robot.panda()
READY = PANDA_Q0
PI = math.pi
LINKS_5_TO_8 = ["panda_link5", "panda_link6", "panda_link7", "panda_link8"]


def column(trace, name):
    """A trace.csv column (strings) as floats: the shortest round-trip decimals, read exactly."""
    return np.array([float(v) for v in trace[name]])


def assert_traces_equal(trace, cli_trace):
    """run_scenario's trace is the CLI's, every f64 equal (timing columns 0)."""
    assert list(trace) == list(cli_trace)
    for name, col in trace.items():
        if name == "solver_iterations":
            assert col.tolist() == [int(v) for v in cli_trace[name]], name
        elif name in ("solve_us", "step_us"):
            assert not col.any(), name
        else:
            assert np.array_equal(col, column(cli_trace, name)), name


# --- the embedded scenarios: run_scenario and from_scenario against `cbf run` ---------------

@pytest.mark.parametrize("name", ["panda-pose", "panda-fov"])
def test_embedded_scenario_is_the_cli_run(cbf_bin, tmp_path, name):
    cli_trace, cli_summary = cli_run(cbf_bin, tmp_path, "--scenario-name", name)
    trace, summary = cs.run_scenario(name=name)
    assert_traces_equal(trace, cli_trace)
    assert summary == cli_summary


@pytest.fixture(scope="module")
def pose_run():
    return cs.run_scenario(name="panda-pose")


def test_from_scenario_reproduces_panda_pose_and_its_reports(pose_run):
    """Stepped from Python, the scenario's controller gives the run's q, u and h (the velocity
    limits' h the input-limit margin, the collision tasks' the smallest pair) bit for bit."""
    trace, _ = pose_run
    c = cs.Controller.from_scenario(name="panda-pose")
    assert c.task_names == ["limits", "velocity", "ball", "self", "pose", "posture"]
    q = c.q0.copy()
    for k in range(c.steps):
        assert all(q[j] == trace[f"q{j}"][k] for j in range(7)), k
        u = c.step(q, k * c.dt)
        assert all(u[j] == trace[f"u{j}"][k] for j in range(7)), k
        if k % 97 == 0 or k == c.steps - 1:
            for r in c.reports():
                assert r.h.min() == trace[f"h_{r.name}"][k], (k, r.name)
                assert r.slack == trace[f"delta_{r.name}"][k], (k, r.name)
        q = q + c.dt * u
    reports = {r.name: r for r in c.reports()}
    assert reports["ball"].h.shape == (10,)  # links 5 to 8 carry 10 spheres: 10 pairs
    assert reports["self"].h.shape[0] > 100  # the default pairs of the Panda's 19 spheres
    velocity = reports["velocity"]
    assert velocity.h.shape == (1,) and velocity.safety and velocity.rho == 1.0
    assert velocity.h[0] == np.min(0.5 * PANDA.velocity_limits - np.abs(c.u))


def panda_pose_by_hand(**kw):
    """The panda-pose scenario's tasks, geometry and schedule, written with the functions."""
    tasks = [
        cs.joint_limits("limits", gain=1.0, alpha=5.0),
        cs.velocity_limits("velocity", scale=0.5),
        cs.collision("ball", gain=1.0, alpha=5.0, margin=0.02, links=LINKS_5_TO_8),
        cs.self_collision("self", gain=1.0, alpha=5.0, margin=0.01),
        cs.ee_pose("pose", gain=1.0, alpha=1.0,
                   target={"xyz": [0.35, 0.45, 0.35], "rpy": [PI, 0.0, 0.0]},
                   position_weight=10.0, orientation_weight=1.0),
        cs.joint_posture("posture", gain=0.1, alpha=1.0, target=READY),
    ]
    events = [{"t": 0.0, "kind": "insert", "task": "pose", "tau": 1.0},
              {"t": 0.0, "kind": "insert", "task": "posture", "tau": 1.0}]
    obstacles = [{"name": "ball", "kind": "sphere", "center": [0.4, 0.2, 0.45], "radius": 0.08}]
    return cs.Controller(PANDA, tasks, [], kappa=30.0, l=1000.0, insertion="inert",
                         switch="rotate", events=events, obstacles=obstacles, spheres="panda", **kw)


def test_hand_built_panda_pose_is_the_embedded_scenario(pose_run):
    trace, _ = pose_run
    mine = panda_pose_by_hand(q0=READY)
    theirs = cs.Controller.from_scenario(name="panda-pose")
    assert mine.task_names == theirs.task_names
    q = theirs.q0.copy()
    for k in range(theirs.steps):
        t = k * theirs.dt
        u = theirs.step(q, t)
        assert np.array_equal(mine.step(q, t), u), t
        if k % 211 == 0:
            for a, b in zip(mine.reports(), theirs.reports()):
                assert a.name == b.name and np.array_equal(a.h, b.h), (t, a.name)
                assert (a.slack, a.rho, a.safety) == (b.slack, b.rho, b.safety), (t, a.name)
        q = q + theirs.dt * u
    # And the run's u is the CLI's (test_embedded_scenario_is_the_cli_run): the last step's.
    assert all(mine.u[j] == trace[f"u{j}"][-1] for j in range(7))


def test_hand_built_panda_fov_is_the_embedded_scenario():
    camera = {"xyz": [0.0, 0.0, 0.05], "rpy": [0.0, 0.0, 0.0]}
    tasks = [
        cs.joint_limits("limits", gain=1.0, alpha=5.0),
        cs.field_of_view("view", gain=1.0, alpha=2.0, camera=camera, point=[0.2, 0.4, 0.0],
                         half_angle=0.7),
        cs.visual_point("visual", gain=1.0, alpha=1.0, camera=camera, point=[0.2, 0.4, 0.0],
                        target=[0.0, 0.0]),
        cs.ee_position("position", gain=1.0, alpha=1.0, target=[0.3, -0.7, 0.4]),
    ]
    events = [
        {"t": 0.0, "kind": "insert", "task": "visual"},
        {"t": 10.0, "kind": "insert", "task": "position"},
        {"t": 20.0, "kind": "swap", "tasks": ["visual", "position"]},
    ]
    mine = cs.Controller(PANDA, tasks, [], events=events)
    theirs = cs.Controller.from_scenario(name="panda-fov")
    q = theirs.q0.copy()
    lowest = math.inf
    for k in range(0, theirs.steps, 7):
        t = k * theirs.dt
        u = theirs.step(q, t)
        assert np.array_equal(mine.step(q, t), u), t
        lowest = min(lowest, mine.reports()[1].h[0])
        q = q + 0.007 * u
    assert lowest >= -1e-6  # the point stays in the cone (to the Euler steps of 7 ms)


# --- each new kind: a hand-built Controller against `cbf run` on the same scenario file -------

HEADER = f"""
name = "kind-test"
dt = 0.001
duration = 0.4
l = 1000.0
kappa = 30.0

[robot]
builtin = "panda"
q0 = {READY!r}
"""


def toml_list(v):
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


FAR = [0.55, 0.35, 0.3]  # m: a position target well away from the ready pose's flange

CASES = {
    # ee_orientation on a link that is not the tip, and one on the tip with a moving target.
    "ee_orientation": (
        """
[[tasks]]
name = "limits"
kind = "joint_limits"
gain = 1.0
alpha = 5.0

[[tasks]]
name = "turn"
kind = "ee_orientation"
gain = 2.0
alpha = 3.0
link = "panda_link6"
target = [0.5, -0.3, 1.2]

[[tasks]]
name = "roll"
kind = "ee_orientation"
gain = 1.0
alpha = 1.0
target = { kind = "ramp", from = [3.141592653589793, 0.0, 0.0], to = [3.0, 0.2, 0.4], t0 = 0.0, t1 = 0.4 }

[[events]]
t = 0.0
kind = "insert"
task = "turn"

[[events]]
t = 0.1
kind = "insert"
task = "roll"
tau = 0.2
""",
        dict(
            tasks=[
                cs.joint_limits("limits", gain=1.0, alpha=5.0),
                cs.ee_orientation("turn", gain=2.0, alpha=3.0, link="panda_link6",
                                  target=[0.5, -0.3, 1.2]),
                cs.ee_orientation("roll", gain=1.0, alpha=1.0,
                                  target={"kind": "ramp", "from": [PI, 0.0, 0.0],
                                          "to": [3.0, 0.2, 0.4], "t0": 0.0, "t1": 0.4}),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "turn"},
                    {"t": 0.1, "kind": "insert", "task": "roll", "tau": 0.2}],
        ),
    ),
    # ee_pose on a link, weights given, a moving position; velocity_limits with its own max.
    "ee_pose": (
        f"""
[[tasks]]
name = "pose"
kind = "ee_pose"
gain = 0.5
alpha = 2.0
link = "panda_link7"
position_weight = 4.0
orientation_weight = 0.5
target = {{ xyz = {{ kind = "sine", center = [0.3, 0.0, 0.6], amplitude = [0.1, 0.1, 0.0], frequency = 1.0 }}, rpy = [3.0, 0.1, -0.2] }}

[[tasks]]
name = "vmax"
kind = "velocity_limits"
max = {toml_list([0.3, 0.3, 0.3, 0.4, 0.5, 0.5, 0.5])}
scale = 0.8

[[events]]
t = 0.0
kind = "insert"
task = "pose"
tau = 0.0
""",
        dict(
            tasks=[
                cs.ee_pose("pose", gain=0.5, alpha=2.0, link="panda_link7",
                           position_weight=4.0, orientation_weight=0.5,
                           target={"xyz": {"kind": "sine", "center": [0.3, 0.0, 0.6],
                                           "amplitude": [0.1, 0.1, 0.0], "frequency": 1.0},
                                   "rpy": [3.0, 0.1, -0.2]}),
                cs.velocity_limits("vmax", max=np.array([0.3, 0.3, 0.3, 0.4, 0.5, 0.5, 0.5]),
                                   scale=0.8),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "pose", "tau": 0.0}],
        ),
    ),
    # velocity_limits (the data sheet's, scaled) binding on a far position target.
    "velocity_limits": (
        f"""
[[tasks]]
name = "limits"
kind = "joint_limits"
gain = 1.0
alpha = 5.0

[[tasks]]
name = "speed"
kind = "velocity_limits"
scale = 0.1

[[tasks]]
name = "reach"
kind = "ee_position"
gain = 1.0
alpha = 20.0
target = {toml_list(FAR)}

[[events]]
t = 0.0
kind = "insert"
task = "reach"
tau = 0.0
""",
        dict(
            tasks=[
                cs.joint_limits("limits", gain=1.0, alpha=5.0),
                cs.velocity_limits("speed", scale=0.1),
                cs.ee_position("reach", gain=1.0, alpha=20.0, target=FAR),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "reach", "tau": 0.0}],
        ),
    ),
    # collision: spheres given one by one, a sphere and a plane obstacle, the filters.
    "collision": (
        """
[[robot.spheres]]
link = "panda_link7"
xyz = [0.0, 0.0, 0.08]
radius = 0.06

[[robot.spheres]]
link = "panda_link8"
radius = 0.05

[[robot.spheres]]
link = "panda_link4"
xyz = [0.0, 0.0, 0.0]
radius = 0.07

[[obstacles]]
name = "ball"
kind = "sphere"
center = [0.45, 0.0, 0.35]
radius = 0.05

[[obstacles]]
name = "table"
kind = "plane"
normal = [0.0, 0.0, 1.0]
offset = 0.3

[[tasks]]
name = "reach"
kind = "ee_position"
gain = 1.0
alpha = 5.0
offset = [0.0, 0.0, 0.1]
link = "panda_link8"
target = [0.45, 0.0, 0.2]

[[tasks]]
name = "avoid"
kind = "collision"
gain = 2.0
alpha = 4.0
margin = 0.01
links = ["panda_link7", "panda_link8"]

[[tasks]]
name = "floor"
kind = "collision"
gain = 1.0
alpha = 10.0
obstacles = ["table"]

[[events]]
t = 0.0
kind = "insert"
task = "reach"
tau = 0.0
""",
        dict(
            tasks=[
                cs.ee_position("reach", gain=1.0, alpha=5.0, offset=[0.0, 0.0, 0.1],
                               link="panda_link8", target=[0.45, 0.0, 0.2]),
                cs.collision("avoid", gain=2.0, alpha=4.0, margin=0.01,
                             links=["panda_link7", "panda_link8"]),
                cs.collision("floor", gain=1.0, alpha=10.0, obstacles=["table"]),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "reach", "tau": 0.0}],
            spheres=[{"link": "panda_link7", "xyz": [0.0, 0.0, 0.08], "radius": 0.06},
                     {"link": "panda_link8", "radius": 0.05},
                     {"link": "panda_link4", "xyz": np.zeros(3), "radius": 0.07}],
            obstacles=[{"name": "ball", "kind": "sphere", "center": [0.45, 0.0, 0.35],
                        "radius": 0.05},
                       {"name": "table", "kind": "plane", "normal": [0.0, 0.0, 1.0],
                        "offset": 0.3}],
        ),
    ),
    # self_collision: the default pairs of the Panda's set, and pairs given by links.
    "self_collision": (
        """
[robot]
spheres = "panda"

[[tasks]]
name = "fold"
kind = "joint_posture"
gain = 1.0
alpha = 2.0
target = [0.0, 1.2, 0.0, -2.9, 0.0, 0.2, 0.785]

[[tasks]]
name = "self"
kind = "self_collision"
gain = 1.0
alpha = 5.0
margin = 0.02

[[tasks]]
name = "arm"
kind = "self_collision"
gain = 3.0
alpha = 2.0
pairs = [["panda_link2", "panda_link7"], ["panda_link1", "panda_link8"]]
safety = false

[[events]]
t = 0.0
kind = "insert"
task = "fold"
tau = 0.0

[[events]]
t = 0.0
kind = "insert"
task = "arm"
level = 0
tau = 0.0
""",
        dict(
            tasks=[
                cs.joint_posture("fold", gain=1.0, alpha=2.0,
                                 target=[0.0, 1.2, 0.0, -2.9, 0.0, 0.2, 0.785]),
                cs.self_collision("self", gain=1.0, alpha=5.0, margin=0.02),
                cs.self_collision("arm", gain=3.0, alpha=2.0, safety=False,
                                  pairs=[("panda_link2", "panda_link7"),
                                         ["panda_link1", "panda_link8"]]),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "fold", "tau": 0.0},
                    {"t": 0.0, "kind": "insert", "task": "arm", "level": 0, "tau": 0.0}],
            spheres="panda",
        ),
    ),
    # field_of_view against a position task that turns the camera away from the point.
    "field_of_view": (
        """
[[tasks]]
name = "view"
kind = "field_of_view"
gain = 1.0
alpha = 5.0
camera = { xyz = [0.0, 0.0, 0.05], rpy = [0.0, 0.0, 0.0] }
point = [0.2, 0.4, 0.0]
half_angle = 0.68

[[tasks]]
name = "away"
kind = "ee_position"
gain = 1.0
alpha = 10.0
target = [0.3, -0.7, 0.4]

[[events]]
t = 0.0
kind = "insert"
task = "away"
tau = 0.0
""",
        dict(
            tasks=[
                cs.field_of_view("view", gain=1.0, alpha=5.0,
                                 camera={"xyz": [0.0, 0.0, 0.05], "rpy": [0.0, 0.0, 0.0]},
                                 point=[0.2, 0.4, 0.0], half_angle=0.68),
                cs.ee_position("away", gain=1.0, alpha=10.0, target=[0.3, -0.7, 0.4]),
            ],
            events=[{"t": 0.0, "kind": "insert", "task": "away", "tau": 0.0}],
        ),
    ),
}


def scenario_text(body):
    """HEADER and body; a body with its own [robot] table adds its keys to HEADER's."""
    if body.lstrip().startswith("[robot]"):
        extra = body.lstrip()[len("[robot]"):]
        return HEADER + extra
    return HEADER + body


@pytest.mark.parametrize("kind", sorted(CASES))
def test_kind_by_hand_is_the_cli_run(cbf_bin, tmp_path, kind):
    """The kind written with its function (and the geometry as Controller arguments) gives, step
    by step, the q, u, h and slack of `cbf run` on the same scenario file, every f64 equal."""
    body, py = CASES[kind]
    path = tmp_path / f"{kind}.toml"
    path.write_text(scenario_text(body))
    (tmp_path / "out").mkdir()
    cli_trace, summary = cli_run(cbf_bin, tmp_path / "out", str(path))
    assert summary["non_optimal_steps"] == 0
    trace, _ = cs.run_scenario(path=path)
    assert_traces_equal(trace, cli_trace)

    py = dict(py)
    c = cs.Controller(PANDA, py.pop("tasks"), [], q0=READY, **py)
    names = c.task_names
    assert names == [n[2:] for n in cli_trace if n.startswith("h_")]
    q = np.array(READY)
    steps = len(cli_trace["t"])
    for k in range(steps):
        assert np.array_equal(q, [float(cli_trace[f"q{j}"][k]) for j in range(7)]), k
        u = c.step(q, k * 0.001)
        assert np.array_equal(u, [float(cli_trace[f"u{j}"][k]) for j in range(7)]), k
        for r in c.reports():
            assert r.h.min() == float(cli_trace[f"h_{r.name}"][k]), (k, r.name)
            assert r.slack == float(cli_trace[f"delta_{r.name}"][k]), (k, r.name)
        q = q + 0.001 * u


def test_each_new_kind_does_its_job():
    """Beyond equality: each kind moves what it should (a sanity check of the cases)."""
    results = {}
    for kind, (_, py) in CASES.items():
        py = dict(py)
        c = cs.Controller(PANDA, py.pop("tasks"), [], **py)
        q = np.array(READY)
        first = None
        for k in range(400):
            q = q + 0.001 * c.step(q, k * 0.001)
            if first is None:
                first = {r.name: r.h.copy() for r in c.reports()}
        results[kind] = (first, {r.name: r for r in c.reports()})
    first, last = results["ee_orientation"]
    assert last["turn"].h[0] > first["turn"][0] * 0.5  # the link turns towards its target
    _, last = results["velocity_limits"]
    assert last["speed"].h[0] >= 0.0 and last["speed"].active  # the far target saturates u
    first, last = results["collision"]
    assert np.all(last["avoid"].h >= -1e-9) and np.all(last["floor"].h >= -1e-9)
    assert last["avoid"].h.shape == (4,)  # 2 spheres x 2 obstacles
    assert last["floor"].h.shape == (3,)  # 3 spheres x the table
    first, last = results["self_collision"]
    assert np.all(last["self"].h >= -1e-9) and last["arm"].h.shape[0] >= 2
    first, last = results["field_of_view"]
    assert first["view"][0] > 0.0 and last["view"].h[0] >= -1e-9  # in the cone, and kept there


# --- velocity limits ---------------------------------------------------------------------

def test_velocity_limits_hold_and_report_their_margin():
    scale = 0.2
    bound = scale * PANDA.velocity_limits
    tasks = [cs.joint_limits("limits", gain=1.0, alpha=5.0),
             cs.velocity_limits("speed", scale=scale),
             cs.ee_position("reach", gain=1.0, alpha=20.0, target=FAR)]
    c = cs.Controller(PANDA, tasks, [["reach"]], l=1e6)
    assert c.task_names == ["limits", "speed", "reach"]
    assert [r.name for r in c.reports()] == c.task_names  # also before the first step
    free = cs.Controller(PANDA, [tasks[0], tasks[2]], [["reach"]], l=1e6)
    assert np.max(np.abs(free.step(READY, 0.0)) / bound) > 1.5  # without: far past the bound
    q = np.array(READY)
    binding = 0
    for k in range(1500):
        u = c.step(q, k * 0.002)
        assert np.all(np.abs(u) <= bound), k  # exactly: the controller clamps into the bounds
        speed = c.reports()[1]
        assert speed.name == "speed" and speed.safety and speed.slack == 0.0
        assert speed.h.shape == (1,) and speed.h[0] == np.min(bound - np.abs(u)), k
        binding += speed.active
        assert speed.active == bool(np.any(bound - np.abs(u) <= 1e-7 * (1 + bound))), k
        q = q + 0.002 * u
    assert binding > 100
    assert np.linalg.norm(PANDA.fk(q)[:3, 3] - FAR) < 0.01  # it still gets there, slower


def test_velocity_limits_on_a_urdf_chain():
    robot = cs.Robot.from_urdf_file(FIXTURES / "exotic.urdf", "base", "tool")
    q0 = [0.3, 0.4, 0.1, 0.2, 0.3]
    reach = cs.ee_position("reach", gain=1.0, alpha=20.0, target=robot.fk(q0)[:3, 3] + 0.2)
    with pytest.raises(ValueError, match=r"tasks\[0\]\.max.*j4"):
        cs.Controller(robot, [cs.velocity_limits("v"), reach], [["reach"]])
    vmax = np.array([1.0, 1.0, 0.1, 1.0, 1.0])
    c = cs.Controller(robot, [cs.velocity_limits("v", max=vmax, scale=0.5), reach],
                      [["reach"]], l=1e6)
    u = c.step(q0, 0.0)
    assert np.all(np.abs(u) <= 0.5 * vmax) and c.reports()[0].active


# --- targets set between steps -----------------------------------------------------------

def test_set_target_of_orientation_and_pose():
    new_rpy, new_pose = [2.9, 0.2, 0.3], [0.4, 0.1, 0.5, 3.0, -0.1, 0.2]
    # Set before the first step: the same commands as a controller built with the target.
    a = cs.Controller(PANDA, [cs.ee_orientation("o", gain=1.0, alpha=2.0, target=[PI, 0, 0])],
                      [["o"]])
    a.set_target("o", new_rpy)
    b = cs.Controller(PANDA, [cs.ee_orientation("o", gain=1.0, alpha=2.0, target=new_rpy)],
                      [["o"]])
    c = cs.Controller(PANDA, [cs.ee_pose("p", gain=1.0, alpha=2.0,
                                          target={"xyz": [0.3, 0, 0.5], "rpy": [PI, 0, 0]})],
                      [["p"]])
    c.set_target("p", np.array(new_pose))
    d = cs.Controller(PANDA, [cs.ee_pose("p", gain=1.0, alpha=2.0,
                                          target={"xyz": new_pose[:3], "rpy": new_pose[3:]})],
                      [["p"]])
    q = np.array(READY)
    for k in range(5):
        assert np.array_equal(a.step(q, k * 0.01), b.step(q, k * 0.01))
        assert np.array_equal(c.step(q, k * 0.01), d.step(q, k * 0.01))
    # With a velocity (the angles' rates, rad/s), the row has a feed-forward: u changes.
    a.set_target("o", new_rpy, velocity=[0.0, 0.0, 0.5])
    assert not np.array_equal(a.step(q, 0.05), b.step(q, 0.05))
    # Driven to a target set mid-run: the orientation error goes to zero (theta ~ exp(-alpha t /
    # 2) with a dear slack, l = 1e9, as for tight tracking: docs/python.md).
    e = cs.Controller(PANDA, [cs.ee_orientation("o", gain=1.0, alpha=5.0, target=[PI, 0, 0])],
                      [["o"]], l=1e9)
    for k in range(2500):
        if k == 100:
            e.set_target("o", new_rpy)
        q = q + 0.002 * e.step(q, k * 0.002)
    r = np.array(PANDA.fk(q)[:3, :3])
    cy, sy = math.cos(0.3), math.sin(0.3)
    cp, sp = math.cos(0.2), math.sin(0.2)
    cr, sr = math.cos(2.9), math.sin(2.9)
    rd = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                   [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                   [-sp, cp * sr, cp * cr]])
    angle = math.acos(max(-1.0, min(1.0, (np.trace(rd.T @ r) - 1) / 2)))
    assert angle < 1e-3, angle
    assert -e.reports()[0].h[0] == pytest.approx(angle**2, rel=1e-2, abs=1e-9)
    # Errors: wrong lengths; a moving target.
    with pytest.raises(ValueError, match="position has 6 entries, expected 3"):
        a.set_target("o", new_pose)
    with pytest.raises(ValueError, match="position has 3 entries, expected 6"):
        c.set_target("p", new_rpy)
    with pytest.raises(ValueError, match="velocity"):
        c.set_target("p", new_pose, velocity=[0.0, 0.0, 0.0])
    moving = cs.Controller(PANDA, [cs.ee_pose(
        "p", gain=1.0, alpha=1.0,
        target={"xyz": [0.3, 0, 0.5], "rpy": {"kind": "ramp", "from": [PI, 0, 0],
                                              "to": [3.0, 0, 0], "t0": 0.0, "t1": 1.0}})],
        [["p"]])
    with pytest.raises(ValueError, match="function of time"):
        moving.set_target("p", new_pose)
    with pytest.raises(ValueError, match="speed"):
        cs.Controller(PANDA, [cs.velocity_limits("speed")], []).set_target("speed", [1.0] * 7)


# --- errors: the scenario checks, with the field named -------------------------------------

BALL = {"name": "ball", "kind": "sphere", "center": [0.5, 0.0, 0.4], "radius": 0.05}
AVOID = cs.collision("avoid", gain=1.0, alpha=5.0)


@pytest.mark.parametrize("tasks, kw, message", [
    # obstacles
    ([AVOID], {"spheres": "panda", "obstacles": [dict(BALL, radius=-0.1)]},
     "Controller: obstacles[0].radius"),
    ([AVOID], {"spheres": "panda", "obstacles": [{"name": "wall", "kind": "plane",
                                                  "normal": [1.0, 1.0, 0.0], "offset": 0.2}]},
     "obstacles[0].normal"),
    ([AVOID], {"spheres": "panda", "obstacles": [{"name": "b", "kind": "sphere",
                                                  "center": [0, 0, 1]}]},
     "obstacles[0].radius"),
    ([AVOID], {"spheres": "panda", "obstacles": [dict(BALL, normal=[0, 0, 1])]},
     "obstacles[0].normal"),
    ([AVOID], {"spheres": "panda", "obstacles": [dict(BALL, kind="cube")]}, "cube"),
    ([AVOID], {"spheres": "panda", "obstacles": [dict(BALL, colour="red")]}, "colour"),
    ([AVOID], {"spheres": "panda", "obstacles": [BALL, BALL]}, "obstacles[1].name"),
    ([AVOID], {"spheres": "panda", "obstacles": [dict(BALL, center=[0.0, float("nan"), 0.0])]},
     "obstacles[0].center"),
    ([cs.collision("avoid", gain=1.0, alpha=5.0, obstacles=["wall"])],
     {"spheres": "panda", "obstacles": [BALL]}, "tasks[0].obstacles[0]"),
    ([AVOID], {"spheres": "panda"}, "obstacles"),  # collision without obstacles
    # spheres
    ([AVOID], {"obstacles": [BALL]}, "Controller: robot.spheres"),  # collision without spheres
    ([cs.self_collision("self", gain=1.0, alpha=5.0)], {}, "robot.spheres"),
    ([AVOID], {"obstacles": [BALL], "spheres": "ur5"}, "ur5"),
    ([AVOID], {"obstacles": [BALL], "spheres": [{"link": "panda_hand", "radius": 0.1}]},
     "robot.spheres[0].link"),
    ([AVOID], {"obstacles": [BALL], "spheres": [{"link": "panda_link7", "radius": 0.0}]},
     "robot.spheres[0].radius"),
    ([AVOID], {"obstacles": [BALL], "spheres": [{"link": "panda_link7", "xyz": [0, 0],
                                                 "radius": 0.1}]}, "spheres"),
    ([AVOID], {"obstacles": [BALL], "spheres": [{"link": "panda_link7", "r": 0.1}]}, "spheres"),
    # unknown links
    ([cs.ee_orientation("o", gain=1.0, alpha=1.0, target=[0, 0, 0], link="panda_hand")], {},
     "Controller: tasks[0].link: 'panda_hand' is not a link of the chain"),
    ([cs.ee_pose("p", gain=1.0, alpha=1.0, target={"xyz": [0, 0, 1], "rpy": [0, 0, 0]},
                 link="gripper")], {}, "tasks[0].link"),
    ([cs.ee_position("x", gain=1.0, alpha=1.0, target=[0, 0, 1], link="nowhere")], {},
     "tasks[0].link"),
    ([cs.keep_set("k", gain=1.0, alpha=1.0, center=[0, 0, 1], radius=1.0, link="nowhere")], {},
     "tasks[0].link"),
    ([cs.collision("avoid", gain=1.0, alpha=5.0, links=["panda_hand"])],
     {"spheres": "panda", "obstacles": [BALL]}, "tasks[0].links[0]"),
    ([cs.self_collision("self", gain=1.0, alpha=5.0, pairs=[["panda_link1", "nowhere"]])],
     {"spheres": "panda"}, "tasks[0].pairs[0]"),
    # the kinds' own keys
    ([cs.ee_orientation("o", gain=1.0, alpha=1.0, target=[0, 0])], {}, "tasks[0].target"),
    ([cs.ee_pose("p", gain=1.0, alpha=1.0, target={"xyz": [0, 0, 1]})], {}, "rpy"),
    ([cs.ee_pose("p", gain=1.0, alpha=1.0, target={"xyz": [0, 0], "rpy": [0, 0, 0]})], {},
     "tasks[0].target.xyz"),
    ([cs.ee_pose("p", gain=1.0, alpha=1.0, target={"xyz": [0, 0, 1], "rpy": [0, 0, 0]},
                 position_weight=-1.0)], {}, "tasks[0].position_weight"),
    ([cs.velocity_limits("v", scale=0.0)], {}, "tasks[0].scale"),
    ([cs.velocity_limits("v", scale=1.5)], {}, "tasks[0].scale"),
    ([cs.velocity_limits("v", max=[1.0] * 6)], {}, "tasks[0].max"),
    ([cs.velocity_limits("v", max=[1.0] * 6 + [-1.0])], {}, "tasks[0].max[6]"),
    ([cs.velocity_limits("v"), cs.velocity_limits("w")], {}, "tasks[1]"),
    ([cs.Task("velocity_limits", "v", gain=1.0)], {}, "tasks[0].gain"),
    ([cs.field_of_view("f", gain=1.0, alpha=1.0, camera={"xyz": [0, 0, 0.05]},
                       point=[0.2, 0.4, 0.0], half_angle=3.5)], {}, "tasks[0].half_angle"),
    ([cs.collision("avoid", gain=1.0, alpha=5.0, margin=-0.01)],
     {"spheres": "panda", "obstacles": [BALL]}, "tasks[0].margin"),
    ([cs.self_collision("self", gain=1.0, alpha=5.0, pairs=[["panda_link1", "panda_link1"]])],
     {"spheres": "panda"}, "tasks[0].pairs[0]"),
])
def test_bad_new_kinds_raise_value_error(tasks, kw, message):
    with pytest.raises(ValueError) as e:
        cs.Controller(PANDA, tasks, [], **kw)
    assert message in str(e.value)


def test_bad_geometry_types_raise_type_error():
    with pytest.raises(TypeError, match="obstacles"):
        cs.Controller(PANDA, [AVOID], [], spheres="panda", obstacles=[object()])
    with pytest.raises(TypeError, match="spheres"):
        cs.Controller(PANDA, [AVOID], [], spheres=3 + 4j, obstacles=[BALL])


def test_velocity_limits_are_not_in_the_stack():
    with pytest.raises(ValueError, match="speed"):
        cs.Controller(PANDA, [cs.velocity_limits("speed")], [["speed"]])
    with pytest.raises(ValueError, match="speed"):
        cs.Controller(PANDA, [cs.velocity_limits("speed")], [],
                      events=[{"t": 0.0, "kind": "insert", "task": "speed"}])


def test_help_of_the_new_kinds_shows_math_and_units():
    assert "h = -gain theta^2" in cs.ee_orientation.__doc__ and "rad^2" in cs.ee_orientation.__doc__
    assert "w_p |p - p_d|^2 + w_R theta^2" in cs.ee_pose.__doc__
    assert "dimensionless" in cs.ee_pose.__doc__ and "1/m^2" in cs.ee_pose.__doc__
    assert "|u_i| <= scale max_i" in cs.velocity_limits.__doc__
    assert "rad/s" in cs.velocity_limits.__doc__
    assert "h = gain (d - margin)" in cs.collision.__doc__ and ", m;" in cs.collision.__doc__
    assert "|c_i - c_j| - r_i - r_j - margin" in cs.self_collision.__doc__
    assert "cos(half_angle)" in cs.field_of_view.__doc__
    assert "dimensionless" in cs.field_of_view.__doc__
    assert "obstacles" in cs.Controller.__doc__ and "spheres" in cs.Controller.__doc__
    assert "ee_pose" in cs.Controller.set_target.__doc__


def test_event_dicts_are_left_as_given():
    events = [{"t": 0.0, "kind": "insert", "task": "reach", "tau": 0.5}]
    reach = cs.ee_position("reach", gain=1.0, alpha=1.0, target=FAR)
    cs.Controller(PANDA, [reach], [], events=events)
    assert events == [{"t": 0.0, "kind": "insert", "task": "reach", "tau": 0.5}]
    cs.Controller(PANDA, [reach], [], events=events)  # and can be given again
