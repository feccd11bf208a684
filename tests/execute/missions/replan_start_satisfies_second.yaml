# Test mission (not a showcase): the start already satisfies p2, which the planner puts second.
# The planner weighs p1 first (0.56 + 0.63) cheaper than p2 first (0 + 2.68); the first letter,
# read at t0, is {p2}: an unplanned co-safe edge, so the executor must plan again from there.
name: replan_start_satisfies_second
system: {model: paper}
initial_state: [0.0, 0.0]
trajectories:
  z1: {type: constant, point: [0.5, 0.5]}
  z2: {type: constant, point: [-1.5, -1.5]}
regions:
  box: {type: box, bounds: {x1: [-5, 5], x2: [-5, 5]}}
predicates:
  p1: {track: z1, epsilon: 0.15}
  p2: {track: z2, epsilon: 2.2}
  safe: {inside: box}
specification:
  cosafe: F p1 & F p2
  safe: G safe
controller:
  name: barrier-actor-critic
  params: {input_bound: 10.0, rtol: 1.0e-4, atol: 1.0e-6}
simulation: {stage_time: 20, total_time: 40, hold_time: 1.0}
