# The "no task" motion of Hak, Mansard & Stasse (2010), section III.B, on Talos.
# Only the right hand is driven, to a point out of the arm's reach: the chest has to bend and
# turn, and the left hand is dragged along although no task controls it.
robot: talos
posture: half_sitting
dt: 0.005          # control period, s (200 Hz)
duration: 4.0      # s
contacts: [left_foot, right_foot]   # both feet kept fixed (top-priority pose tasks)
tasks:
  - name: right_hand
    kind: position
    frames: [right_hand]
    gain: 2.0                       # 1/s
    offset: [0.65, -0.15, 0.35]     # m, from the initial hand position (world axes)
