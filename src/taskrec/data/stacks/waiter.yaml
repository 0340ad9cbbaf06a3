# The waiter: the left hand carries a tray, kept level by an orientation task, while the right
# hand places a plate on it; then both hands return.
robot: talos
posture: half_sitting
dt: 0.005
duration: 4.5
contacts: [left_foot, right_foot]
transition: 0.02
tasks:
  - {name: torso_upright, kind: orientation, frames: [torso], gain: 5.0}   # holds
  - {name: tray_level, kind: orientation, frames: [left_hand], gain: 5.0}
  - {name: tray, kind: position, frames: [left_hand], gain: 3.0, offset: [0.2, 0.0, 0.1]}
  - {name: balance, kind: com, dims: [0, 1], gain: 5.0}
events:
  - {at: 1.2, push: {name: plate, kind: position, frames: [right_hand], gain: 3.0, offset: [0.25, 0.05, 0.15]}}
  - {at: 3.0, set: tray, target: initial}
  - {at: 3.0, set: plate, target: initial}
