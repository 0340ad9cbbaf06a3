# The "task" motion of Hak, Mansard & Stasse (2010), section III.B, on Talos: the same right-hand
# reach as paper_reach_no_task.yaml, plus a task on the left hand whose target is where the left
# hand ended in the "no task" motion. The two motions look alike; only the second controls the
# left hand. (tests/test_examples.py checks that this target is still that end point.)
robot: talos
posture: half_sitting
dt: 0.005          # s
duration: 4.0      # s
contacts: [left_foot, right_foot]
tasks:
  - name: right_hand
    kind: position
    frames: [right_hand]
    gain: 2.0                       # 1/s
    offset: [0.65, -0.15, 0.35]     # m
  - name: left_hand
    kind: position
    frames: [left_hand]
    gain: 2.0                       # 1/s
    target: [0.1638, 0.4143, 0.7909]  # m, world: the left hand's end point without this task
