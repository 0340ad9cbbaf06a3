# Reach, hold, return with the right hand: the hand is driven forward, stopped where it is before
# it arrives (its target becomes its current position), then sent back to where it started.
robot: talos
posture: half_sitting
dt: 0.005
duration: 4.0
contacts: [left_foot, right_foot]
transition: 0.02
tasks:
  - {name: right_hand, kind: position, frames: [right_hand], gain: 2.0, offset: [0.3, -0.05, 0.15]}
  - {name: balance, kind: com, dims: [0, 1], gain: 5.0}
events:
  - {at: 1.2, set: right_hand, offset: [0.0, 0.0, 0.0]}     # hold
  - {at: 2.4, set: right_hand, target: initial, gain: 3.0}  # return
