"""A Panda tracking a moving target under its joint and velocity limits, pink-style
(docs/python.md)."""
import time

import numpy as np

import cbf_stack as cs

robot = cs.Robot.panda()
q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # rad
p0 = robot.fk(q)[:3, 3]
tasks = [cs.joint_limits("limits", gain=1.0, alpha=5.0),  # safety: q_min < q < q_max
         cs.velocity_limits("speed"),  # hard bounds |u_i| <= the data sheet's 2.175-2.61 rad/s
         cs.ee_position("reach", gain=1.0, alpha=10.0, target=p0)]  # h = -|p - p_d|^2, m^2
controller = cs.Controller(robot, tasks, [["reach"]], l=1e9)  # dear slack: tight tracking
dt, u, times, peak = 0.002, np.zeros(robot.dof), [], 0.0
for k in range(5000):  # 10 s at 500 Hz
    t = k * dt
    w = 2 * np.pi * 0.2  # the target circles at 0.2 Hz, 10 cm radius
    target = p0 + 0.1 * np.array([np.sin(w * t), 1 - np.cos(w * t), 0])
    controller.set_target("reach", target, velocity=0.1 * w * np.array([np.cos(w * t), np.sin(w * t), 0]))
    start = time.perf_counter()
    controller.step(q, t, out=u)
    times.append(time.perf_counter() - start)
    # The controller enforces the velocity limits; this loop measures how close u comes.
    peak = max(peak, np.max(np.abs(u) / robot.velocity_limits))
    q += dt * u
error = np.linalg.norm(robot.fk(q)[:3, 3] - target)  # q after the last step, target of it
print(f"step: median {np.median(times) * 1e6:.1f} us, p99 {np.percentile(times, 99) * 1e6:.1f} us")
print(f"tracking error at 10 s: {error * 1e3:.2f} mm; peak |u| / velocity limit: {peak:.2f}")
assert error < 2e-3 and peak < 1.0 and np.all((q > robot.lower_limits) & (q < robot.upper_limits))
