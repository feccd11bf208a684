# Van der Pol tracking a circle it cannot follow exactly (x1' = x2 against z1' = 0.5 z2): the
# policy's own closed loop leaves eps = 0.3 after acceptance, so the model-based hold cannot
# certify the goal's tolerance; it is certified on the safe set (the box) alone (issue 10, a
# mission outside missions/: the sampled hold fired 10 events in 31 steps, worst goal distance
# 0.50; the relaxed certificate 1 event, worst 0.40).
name: vdp_circle_hold
system:
  states: [x1, x2]
  inputs: [u]
  f: ["x2", "(1 - x1**2)*x2 - x1"]
  g: [["0"], ["1"]]
initial_state: [0.5, 0.0]
trajectories:
  circle: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 1]}
regions:
  box: {type: box, bounds: {x1: [-3, 3], x2: [-3, 3]}}
predicates:
  near: {track: circle, epsilon: 0.3}
  in_box: {inside: box}
specification:
  cosafe: "F near"
  safe: "G in_box"
controller:
  name: barrier-actor-critic
  params: {Q: 50, input_bound: 5}
simulation: {stage_time: 40, total_time: 60, hold_time: 5, horizon: 50, seed: 0}
