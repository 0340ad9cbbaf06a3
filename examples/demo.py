"""``taskrec demo`` in Python: the paper's look-alike reaching motions, told apart.

Both motions drive the right hand; in the second the left hand is driven too, to where the chest
dragged it in the first. Recognition finds a left-hand task only in the second.

Run: ``python examples/demo.py``.
"""

import os

import taskrec
from taskrec.control.examples import example_stack

#: At most this many seconds of motion are simulated (the tests set it to run quickly).
SECONDS = float(os.environ.get("TASKREC_EXAMPLE_SECONDS", "inf"))

for stack in ("paper_reach_no_task.yaml", "paper_reach_task.yaml"):
    scenario = taskrec.load_stack_file(example_stack(stack))
    motion = taskrec.simulate(
        scenario.robot, scenario.q0, scenario.stack, scenario.dt, min(scenario.duration, SECONDS)
    )
    result = taskrec.recognize(scenario.robot, motion)
    left = [t.name for t in result.moving if "left_hand" in t.name]
    print(f"{stack}: moving tasks {[t.name for t in result.moving]}; left hand: {left or 'none'}")
