"""``taskrec info`` in Python: load a motion file, checked against its robot, and summarize it.

Run: ``python examples/info.py MOTION`` (e.g. the ``scale.npz`` of ``examples/simulate.py``).
"""

import sys

import taskrec

path = sys.argv[1] if len(sys.argv) > 1 else "examples_out/scale.npz"
motion = taskrec.load_motion(path)  # refused with one line if it does not fit its robot
robot = taskrec.load_robot(motion.robot)
print(
    f"{path}: robot {motion.robot}, {len(motion)} samples, {motion.duration:g} s, "
    f"dt {motion.dt * 1e3:g} ms, nq {motion.q.shape[1]} (model nq {robot.nq})"
)
