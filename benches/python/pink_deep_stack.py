"""pink's cost per control step against the number of position tasks, for docs/benchmarks.md.

The peer of the `deep_stack` criterion bench: the same Panda (robot-kin's URDF fixture), N
position tasks on the flange with targets on a 10 cm circle around (0.4, 0, 0.5) m, joint limits
(pink's ConfigurationLimit) and dt = 1 ms, each step one `pink.solve_ik` and one Euler update.
pink has no priorities: its tasks are weighted in one least-squares cost, so this is the cost of
the same number of tasks, not of the same stack. Not part of the tests; needs
`pip install pin-pink quadprog daqp` (run: python benches/python/pink_deep_stack.py).
"""

import math
import pathlib
import statistics
import sys
import time

import numpy as np
import pinocchio as pin
import pink
from pink.tasks import FrameTask

URDF = pathlib.Path(__file__).resolve().parents[2] / "crates/robot-kin/tests/fixtures/panda.urdf"
READY = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])


def median_step_us(n_tasks: int, solver: str, steps: int = 3000) -> float:
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    q = pin.neutral(model)  # the fixture also has the two finger joints
    q[:7] = READY
    configuration = pink.Configuration(model, data, q)
    tasks = []
    for i in range(n_tasks):
        angle = 2.0 * math.pi * i / n_tasks
        task = FrameTask("panda_link8", position_cost=1.0, orientation_cost=0.0)
        target = configuration.get_transform_frame_to_world("panda_link8").copy()
        target.translation = np.array([0.4 + 0.1 * math.cos(angle), 0.1 * math.sin(angle), 0.5])
        task.set_target(target)
        tasks.append(task)
    dt = 1e-3
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        v = pink.solve_ik(configuration, tasks, dt, solver=solver)
        times.append(time.perf_counter() - start)
        configuration.integrate_inplace(v, dt)
    return 1e6 * statistics.median(times[steps // 3 :])


def main() -> None:
    solver = sys.argv[1] if len(sys.argv) > 1 else "daqp"
    base = None
    print(f"pink {pink.__version__}, pinocchio {pin.__version__}, solver {solver}")
    for n in (1, 2, 4, 8, 16):
        us = median_step_us(n, solver)
        base = base or us
        print(f"N = {n:2d}: solve_ik median {us:8.1f} us  x{us / base:.2f}")


if __name__ == "__main__":
    main()
