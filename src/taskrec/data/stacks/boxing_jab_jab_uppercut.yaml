# A left jab, a right jab (cross) and a left uppercut from a guard. Each punch re-targets a hand
# forward and then back to the guard; the gaze stays on the opponent.
robot: talos
posture: half_sitting
dt: 0.005
duration: 5.0
contacts: [left_foot, right_foot]
transition: 0.02
tasks:
  - {name: torso_upright, kind: orientation, frames: [torso], gain: 5.0}   # holds
  - {name: left_hand, kind: position, frames: [left_hand], gain: 6.0, offset: [0.15, 0.05, 0.15]}
  - {name: right_hand, kind: position, frames: [right_hand], gain: 6.0, offset: [0.15, -0.05, 0.15]}
  - {name: balance, kind: com, dims: [0, 1], gain: 5.0}
  - {name: look, kind: gaze, frames: [head], gain: 3.0, point: [2.0, 0.0, 1.4]}
events:
  - {at: 1.0, set: left_hand, offset: [0.25, 0.05, 0.05], gain: 9.0}    # left jab
  - {at: 1.6, set: left_hand, offset: [-0.25, -0.05, -0.05], gain: 6.0} # back to guard
  - {at: 2.4, set: right_hand, offset: [0.25, -0.05, 0.05], gain: 9.0}  # right jab
  - {at: 3.0, set: right_hand, offset: [-0.25, 0.05, -0.05], gain: 6.0} # back to guard
  - {at: 3.8, set: left_hand, offset: [0.15, 0.0, 0.2], gain: 8.0}     # left uppercut
  - {at: 4.4, set: left_hand, offset: [-0.15, 0.0, -0.2], gain: 6.0}   # back to guard
