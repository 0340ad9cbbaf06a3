"""``taskrec recognize --follow`` in Python: a motion recognized as it arrives, sample by sample.

Simulates the shipped reach–hold–return (the right hand is sent forward, stopped, sent back),
pushes its samples one at a time into a streaming recognizer, prints each event as it happens
(a task started, finished, or its estimate refined), then the segments it ended with and the
time it took per sample.

Run: ``python examples/follow.py``.
"""

import os
import time

import taskrec
from taskrec.control.examples import example_stack
from taskrec.sequence.stream import Recognizer

#: At most this many seconds of motion are simulated (the tests set it to run quickly).
SECONDS = float(os.environ.get("TASKREC_EXAMPLE_SECONDS", "inf"))

scenario = taskrec.load_stack_file(example_stack("reach_hold_return.yaml"))
scenario.duration = min(scenario.duration, SECONDS)
motion = scenario.simulate()
print("events at", [event.time for event in scenario.events], "s")

recognizer = Recognizer(scenario.robot, contacts=["left_foot", "right_foot"])
started = time.perf_counter()
for t, q in zip(motion.t, motion.q, strict=True):
    for event in recognizer.push(t, q):
        print(event.line())
for event in recognizer.flush():
    print(event.line())
seconds = time.perf_counter() - started

for seg in recognizer.segments:
    tasks = ", ".join(f"{t.name} ({t.gain:.2f}/s)" for t in seg.result.moving) or "(still)"
    print(f"{seg.start:5.2f}-{seg.end:5.2f} s  {tasks}")
print(f"{1e3 * seconds / len(motion):.2f} ms per sample, {recognizer.buffered} samples held")
