# Test mission designed to fail: the circle z1 that p1 tracks passes through the obstacle that
# the safe part forbids (G !obs).  The barrier cannot enforce !obs (it is not the safety
# polytope), so the monitor must catch it: the safe automaton reads a bad prefix (exit code 1).
name: reference_crosses_avoid
system: {model: paper}
initial_state: [0.0, 0.5]
trajectories:
  z1: {type: linear, H: [[0, 0.5], [-0.5, 0]], z0: [0, 0.5]}
regions:
  box: {type: box, bounds: {x1: [-30, 30], x2: [-30, 30]}}
  obstacle: {type: box, bounds: {x1: [0.2, 0.8], x2: [-0.3, 0.3]}}
predicates:
  p1: {track: z1, epsilon: 0.6}
  inbox: {inside: box}
  obs: {inside: obstacle}
specification:
  cosafe: F p1
  safe: G (inbox & !obs)
controller:
  name: barrier-actor-critic
  params: {input_bound: 10.0, rtol: 1.0e-4, atol: 1.0e-6}
simulation: {stage_time: 20, total_time: 40, hold_time: 15.0}
