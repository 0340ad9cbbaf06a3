"""``taskrec segment`` in Python: a long motion cut where its stack changes, each piece recognized.

Simulates the shipped boxing sequence (guard, left jab, right jab, left uppercut; every punch a
scheduled re-target of a hand), segments it, prints each segment's moving tasks and writes the
segmentation JSON.

Run: ``python examples/segment.py [OUT_DIR]`` (default ``examples_out``).
"""

import os
import sys
from pathlib import Path

import taskrec
from taskrec.control.examples import example_stack

#: At most this many seconds of motion are simulated (the tests set it to run quickly).
SECONDS = float(os.environ.get("TASKREC_EXAMPLE_SECONDS", "inf"))

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
out.mkdir(exist_ok=True)
scenario = taskrec.load_stack_file(example_stack("boxing_jab_jab_uppercut.yaml"))
scenario.duration = min(scenario.duration, SECONDS)
motion = scenario.simulate()
print("events at", [event.time for event in scenario.events], "s")

result = taskrec.segment(scenario.robot, motion, contacts=["left_foot", "right_foot"])
for seg in result.segments:
    tasks = ", ".join(f"{t.name} ({t.gain:.1f}/s)" for t in seg.result.moving) or "(still)"
    print(f"{seg.start:5.2f}-{seg.end:5.2f} s  {tasks}")
taskrec.save_segmentation(result, out / "boxing_segments.json", overwrite=True)
print(f"wrote {out / 'boxing_segments.json'}")
