"""pink's cost per control step for a pose task with limits, the peer of `panda_pose_step`.

The same Panda (robot-kin's URDF fixture) from its ready pose, a FrameTask on the flange (position
and orientation, the target of the embedded `panda-pose` scenario: xyz (0.35, 0.45, 0.35) m, the
flange pointing down), a PostureTask towards the ready pose, pink's ConfigurationLimit (joint
limits) and VelocityLimit (half the data sheet's velocity limits, as `panda-pose`), dt = 1 ms, each
step one `pink.solve_ik` and one Euler update. pink's collision barriers need collision geometry
(coal), which the fixture does not carry: this is a pose task with limits, without the collision
and self-collision rows `panda-pose` also has. Not part of the tests; needs
`pip install pin-pink quadprog daqp` (run: python benches/python/pink_pose.py [solver]).
"""

import pathlib
import statistics
import sys
import time

import numpy as np
import pinocchio as pin
import pink
from pink.limits import ConfigurationLimit, VelocityLimit
from pink.tasks import FrameTask, PostureTask

URDF = pathlib.Path(__file__).resolve().parents[2] / "crates/robot-kin/tests/fixtures/panda.urdf"
READY = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])
HALF_VELOCITY_LIMITS = 0.5 * np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])


def step_times_us(solver: str, steps: int = 3000) -> list:
    model = pin.buildModelFromUrdf(str(URDF))
    model.velocityLimit[:7] = HALF_VELOCITY_LIMITS
    data = model.createData()
    q = pin.neutral(model)  # the fixture also has the two finger joints
    q[:7] = READY
    configuration = pink.Configuration(model, data, q)
    pose = FrameTask("panda_link8", position_cost=1.0, orientation_cost=1.0)
    target = pin.SE3(pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0), np.array([0.35, 0.45, 0.35]))
    pose.set_target(target)
    posture = PostureTask(cost=1e-2)
    posture.set_target(q.copy())
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    dt = 1e-3
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        v = pink.solve_ik(configuration, [pose, posture], dt, solver=solver, limits=limits)
        times.append(time.perf_counter() - start)
        configuration.integrate_inplace(v, dt)
    return [1e6 * t for t in times[steps // 3 :]]


def main() -> None:
    solver = sys.argv[1] if len(sys.argv) > 1 else "daqp"
    print(f"pink {pink.__version__}, pinocchio {pin.__version__}, solver {solver}")
    times = sorted(step_times_us(solver))
    p50, p99 = statistics.median(times), times[int(0.99 * (len(times) - 1))]
    print(f"pose + posture + limits: solve_ik p50 {p50:.1f} us, p99 {p99:.1f} us")


if __name__ == "__main__":
    main()
