# The paper's plant and targets in a hexagon of half-width 2.5 (three rows for two states) with
# the paper's Q = 800, chosen there for a box of half-width 30.  In this small set the barrier
# coordinates stretch about 15 times more, the policy's gain at the second target is about 40
# (u saturates at 3 once |x - z| > 0.08) and the held input chatters in stage 2: about 220
# events in 240 solver steps, some 4 ms apart.  The runner warns (docs/theory/holds.md "Events that
# chatter"); with Q = 10 (the test sets it) the stage needs about 16 events in 37 steps.
name: hexagon_chatter
system:
  states: [x1, x2]
  inputs: [u]
  f: ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
  g: [["0"], ["cos(2*x1) + 2"]]
initial_state: [1.0, -1.0]
trajectories:
  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
  z2: {type: constant, point: [-1.0985, -1.0985]}
regions:
  hexagon:
    type: polytope
    A: [[1, 0], [0.5, 0.866], [-0.5, 0.866]]
    lower: [-2.5, -2.5, -2.5]
    upper: [2.5, 2.5, 2.5]
predicates:
  p1: {track: z1, epsilon: 0.6}
  p2: {track: z2, epsilon: 0.6}
  in_hexagon: {inside: hexagon}
specification:
  cosafe: "F p2 & (!p2 U p1)"
  safe: "G in_hexagon"
controller:
  name: barrier-actor-critic
  params: {Q: 800}
simulation: {stage_time: 60, total_time: 200, hold_time: 5, horizon: 100, seed: 0}
