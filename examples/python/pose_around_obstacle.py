"""The Panda's flange carried to a pose past a ball, under collision, self-collision, joint and
velocity limits: the embedded scenario panda-pose written in Python (docs/python.md)."""
import numpy as np

import cbf_stack as cs

robot = cs.Robot.panda()
q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # rad
ball = {"name": "ball", "kind": "sphere", "center": [0.4, 0.2, 0.45], "radius": 0.08}  # m
tasks = [
    cs.joint_limits("limits", gain=1.0, alpha=5.0),
    cs.velocity_limits("speed", scale=0.5),  # |u_i| <= half the data sheet's, rad/s
    cs.collision("ball", gain=1.0, alpha=5.0, margin=0.02,  # h = d - margin, m, per pair
                 links=["panda_link5", "panda_link6", "panda_link7", "panda_link8"]),
    cs.self_collision("self", gain=1.0, alpha=5.0, margin=0.01),
    cs.ee_pose("pose", gain=1.0, alpha=1.0, position_weight=10.0,  # flange pointing down
               target={"xyz": [0.35, 0.45, 0.35], "rpy": [np.pi, 0.0, 0.0]}),
]
controller = cs.Controller(robot, tasks, [["pose"]], obstacles=[ball], spheres="panda")
dt, closest, fastest = 0.001, np.inf, 0.0
for k in range(8000):  # 8 s at 1 kHz
    u = controller.step(q, k * dt)
    h = {r.name: r.h for r in controller.reports()}
    closest = min(closest, h["ball"].min())  # m beyond the 2 cm margin
    fastest = max(fastest, np.max(np.abs(u) / robot.velocity_limits))
    q += dt * u
error = np.linalg.norm(robot.fk(q)[:3, 3] - [0.35, 0.45, 0.35])
print(f"position error {error * 1e3:.1f} mm, pose h {h['pose'][0]:.2e}, "
      f"closest to the ball {closest * 1e3:.3f} mm past the margin, peak |u| / limit {fastest:.2f}")
assert closest >= 0.0 and fastest <= 0.5 and error < 0.02
