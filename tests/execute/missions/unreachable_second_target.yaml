# Test mission designed to fail: the second target (p2, within 0.05 of [4, 4]) cannot be
# reached within the stage time of 1.5 s; the run must stop with a time-out (exit code 1).
name: unreachable_second_target
system: {model: paper}
initial_state: [1.0, -1.0]
trajectories:
  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
  z2: {type: constant, point: [4.0, 4.0]}
regions:
  box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}
predicates:
  p1: {track: z1, epsilon: 0.6}
  p2: {track: z2, epsilon: 0.05}
  p3: {inside: box}
specification:
  cosafe: F p2 & (!p2 U p1)
  safe: G p3
controller:
  name: barrier-actor-critic
  params: {input_bound: 10.0, rtol: 1.0e-4, atol: 1.0e-6}
simulation: {stage_time: 1.5, total_time: 20, hold_time: 1.0}
