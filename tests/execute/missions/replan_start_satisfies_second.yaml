# Test mission (not a showcase): the start already satisfies p2, which the planner puts second.
# Planner weights (distance to the eps-ball, from where the previous stage ends):
#   p1 first: (1.414 - 0.2) + (2.828 - 1.6) = 2.44;   p2 first: 0 + (2.828 - 0.2) = 2.63.
# The first letter, read at t0, is {p2, safe}: an unplanned co-safe edge, so the executor must
# plan again from the state reached and then only p1 is left.
name: replan_start_satisfies_second
system: {model: paper}
initial_state: [0.0, 0.0]
trajectories:
  z1: {type: constant, point: [1.0, 1.0]}
  z2: {type: constant, point: [-1.0, -1.0]}
regions:
  box: {type: box, bounds: {x1: [-5, 5], x2: [-5, 5]}}
predicates:
  p1: {track: z1, epsilon: 0.2}
  p2: {track: z2, epsilon: 1.6}
  safe: {inside: box}
specification:
  cosafe: F p1 & F p2
  safe: G safe
controller:
  name: barrier-actor-critic
  params: {Q: 100, rtol: 1.0e-4, atol: 1.0e-6}
simulation: {stage_time: 30, total_time: 60, hold_time: 1.0, horizon: 50}
