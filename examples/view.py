"""``taskrec view`` in Python: the motion in 3-D, live in the browser (viser) or as a static page.

Needs the viewer extra: ``pip install 'taskrec[viewer]'``. Writes the static replay page (the
observed motion, its replay translucent blue and the recognized targets as red spheres); with
``--live`` serves it at http://127.0.0.1:8080 until Ctrl-C.

Run: ``python examples/view.py [OUT_DIR] [--live]`` after ``examples/recognize.py`` and
``examples/replay.py`` (same OUT_DIR).
"""

import sys
from pathlib import Path

import taskrec
from taskrec.apps import viewer

args = [a for a in sys.argv[1:] if not a.startswith("--")]
out = Path(args[0] if args else "examples_out")
result = taskrec.load_result(out / "scale.json")
robot = taskrec.load_robot(result.robot)
motion = taskrec.load_motion(out / "scale.npz", robot)
replayed = taskrec.load_motion(out / "scale_replay.npz", robot)
markers = viewer.target_markers(robot, result, motion.q[0])
page = viewer.export_static_html(
    robot, motion, out / "replay.html", compare=replayed, markers=markers, overwrite=True
)
print(f"wrote {page} ({page.stat().st_size / 1e6:.1f} MB): plays offline in a browser")
if "--live" in sys.argv:
    live = viewer.LiveViewer(robot, motion, replayed, markers, port=8080)
    print(f"serving {live.url}; Ctrl-C to stop")
    try:
        live.serve()
    except KeyboardInterrupt:
        pass
    finally:
        live.close()
