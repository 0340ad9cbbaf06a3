"""``taskrec replay`` in Python: re-execute a recognized stack and compare it with the motion.

Run: ``python examples/replay.py [OUT_DIR]`` after ``examples/recognize.py`` (same OUT_DIR).
"""

import sys
from pathlib import Path

import taskrec

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
result = taskrec.load_result(out / "scale.json")
robot = taskrec.load_robot(result.robot)
motion = taskrec.load_motion(out / "scale.npz", robot)
report = taskrec.replay(robot, result, motion)
print(f"joint RMS {report.joint_rms:.2e} rad, base RMS {report.base_rms * 1e3:.3f} mm")
for name, rms in report.task_rms.items():
    print(f"  {name:<24} RMS error vs observed {rms:.2e}")
taskrec.save_motion(report.motion, out / "scale_replay.npz", robot=robot, overwrite=True)
print(f"wrote {out / 'scale_replay.npz'}")
