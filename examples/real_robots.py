"""Real robots in faultkin: a URDF with CAD meshes, a robot file, and a figure.

Run:  python examples/real_robots.py [OUT_DIR]

1. Loads the Franka Panda from its URDF (``pip install faultkin[robots]``), with the collision
   meshes of every link folded into the link frames.
2. Computes the failure measure ô_i of every joint (English & Maciejewski eq. 22) for a 0.1 rad
   calibration error and for a free-swinging failure, at the middle of the joint ranges.
3. Writes the robot as a TOML robot file and reads it back (same kinematics, same objects).
4. Draws the arm with its objects into OUT_DIR/panda.png.
"""

import os
import sys

import faultkin
import numpy as np
from faultkin.plots import plot_robot

out_dir = sys.argv[1] if len(sys.argv) > 1 else "."
os.makedirs(out_dir, exist_ok=True)

robot = faultkin.models.panda()  # or faultkin.load_urdf("my_arm.urdf", tip="tool0")
q = robot.qlim.mean(axis=0)  # mid-range of every joint (radians)
objects = robot.link_objects("collision")  # one Moments per link, density 1

calibration = faultkin.measures(robot, q, faultkin.Calibration(0.1), objects, phi="euclidean")
free_swing = faultkin.measures(robot, q, faultkin.FreeSwinging((0, 0, -9.81)), objects, phi="path")
print(f"{robot.name}: {robot.n} joints, collision volume {sum(m.m for m in objects):.5f} m^3")
print(" i  joint            ô_i calibration   ô_i free-swinging")
for i, name in enumerate(robot.joint_names):
    print(f"{i:2d}  {name:15s}  {calibration[i]:15.4e}  {free_swing[i]:17.4e}")

path = os.path.join(out_dir, "panda.toml")
with open(path, "w") as f:
    f.write(faultkin.to_toml(robot))
again = faultkin.load(path)
assert np.allclose(again.fkine(q), robot.fkine(q), atol=1e-15)
print(f"wrote {path} and read it back: same tool pose")

ax = plot_robot(robot, q, objects=objects, title=f"{robot.name}, mid-range configuration")
ax.figure.savefig(os.path.join(out_dir, "panda.png"), dpi=110)
print(f"drew {os.path.join(out_dir, 'panda.png')}")
