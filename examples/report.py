"""``taskrec report`` in Python: the HTML report of a recognition, as one self-contained page.

Run: ``python examples/report.py [OUT_DIR]`` after ``examples/recognize.py`` (same OUT_DIR).
"""

import sys
from pathlib import Path

import taskrec

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
result = taskrec.load_result(out / "scale.json")
robot = taskrec.load_robot(result.robot)
motion = taskrec.load_motion(out / "scale.npz", robot)
page = taskrec.write_report(
    robot, result, motion, out / "report.html", overwrite=True, sources={"motion": "scale.npz"}
)
print(f"wrote {page} ({page.stat().st_size / 1e3:.0f} kB): open it in a browser")
