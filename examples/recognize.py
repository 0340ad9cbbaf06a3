"""``taskrec recognize`` in Python: which tasks produced a motion, with gains and targets.

Simulates 2 s of the paper's scale test, recognizes it (contacts detected, default candidates),
prints the stack and writes the result as JSON and the HTML report.

Run: ``python examples/recognize.py [OUT_DIR]`` (default ``examples_out``).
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
scenario = taskrec.load_stack_file(example_stack("paper_scale_test.yaml"))
robot = scenario.robot
duration = min(2.0, SECONDS)
motion = taskrec.simulate(robot, scenario.q0, scenario.stack, dt=scenario.dt, duration=duration)

result = taskrec.recognize(robot, motion)
for task in result.tasks:
    gain = "hold" if task.gain is None else f"gain {task.gain:.3f} 1/s"
    print(f"priority {task.priority}  {task.name:<24} {gain}")
print(f"contacts {result.contacts}; complete: {result.complete}")
taskrec.save_result(result, out / "scale.json", overwrite=True)
taskrec.save_motion(motion, out / "scale.npz", robot=robot, overwrite=True)
taskrec.write_report(robot, result, motion, out / "scale_report.html", overwrite=True)
print(f"wrote {out / 'scale.json'} and {out / 'scale_report.html'}")
