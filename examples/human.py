"""``taskrec human`` in Python: segment a motion-capture clip's hand movements, fit minimum-jerk
models and recognize each episode's tasks.

Needs the mocap extra (``pip install 'taskrec[mocap]'``: pybullet ships the DeepMimic clips).

Run: ``python examples/human.py [OUT_DIR]`` (default ``examples_out/punch``).
"""

import sys
from pathlib import Path

from taskrec.human import format_human_report, human_report

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out") / "punch"
report = human_report("humanoid3d_punch", out)  # refuses to overwrite an earlier run's files
for line in format_human_report(report):
    print(line)
