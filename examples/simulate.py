"""``taskrec simulate`` in Python: run a shipped stack file through the stack-of-tasks controller,
save the motion and plot the task errors.

Run: ``python examples/simulate.py [OUT_DIR]`` (default ``examples_out``).
"""

import os
import sys
from pathlib import Path

import numpy as np

import taskrec
from taskrec.apps.plots import plot_task_errors
from taskrec.control.examples import example_stack

#: At most this many seconds of motion are simulated (the tests set it to run quickly).
SECONDS = float(os.environ.get("TASKREC_EXAMPLE_SECONDS", "inf"))

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
out.mkdir(exist_ok=True)
scenario = taskrec.load_stack_file(example_stack("paper_scale_test.yaml"))
motion = taskrec.simulate(
    scenario.robot, scenario.q0, scenario.stack, dt=scenario.dt, duration=min(2.0, SECONDS)
)
taskrec.save_motion(motion, out / "scale.npz", robot=scenario.robot, overwrite=True)
errors = taskrec.task_errors(scenario.robot, motion, scenario.stack)  # name -> (T, dim)
kinds = {task.name: task.kind for task in scenario.stack.tasks}
plot_task_errors(motion.t, errors, kinds, out / "scale_errors.png")
for name, error in errors.items():
    start, end = np.linalg.norm(error[0]), np.linalg.norm(error[-1])
    print(f"{name:<24} |e(0)| {start:.3g}  |e(end)| {end:.3g}")
print(f"wrote {out / 'scale.npz'} ({len(motion)} samples) and {out / 'scale_errors.png'}")
