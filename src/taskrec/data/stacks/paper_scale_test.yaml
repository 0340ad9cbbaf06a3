# The scale test of Hak, Mansard & Stasse (2010), section IV.B, on Talos: right hand, left hand,
# head, centre-of-mass balance and a constant distance between the feet, in one stack.
robot: talos
posture: half_sitting
dt: 0.005          # s
duration: 5.0      # s
contacts: [left_foot]               # the left foot is fixed; the right one is kept at distance
tasks:
  - name: feet_distance
    kind: relative_position
    frames: [left_foot, right_foot]
    gain: 5.0                       # 1/s; holds its initial value (no target, no offset)
  - name: balance
    kind: com
    dims: [0, 1]
    gain: 3.0                       # 1/s; CoM kept over its initial ground projection
  - name: right_hand
    kind: position
    frames: [right_hand]
    gain: 2.0                       # 1/s
    offset: [0.30, -0.10, 0.30]     # m
  - name: left_hand
    kind: position
    frames: [left_hand]
    gain: 1.5                       # 1/s
    offset: [0.25, 0.05, 0.20]      # m
  - name: head
    kind: gaze
    frames: [head]
    gain: 1.0                       # 1/s
    point: [1.5, -0.4, 1.0]         # m, world point the head camera turns to
