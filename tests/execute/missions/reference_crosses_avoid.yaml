# Test mission designed to fail: to reach p1 (within 0.2 of [1, 1]) from [0, 0] the state must
# cross the band 0.3 <= x1 <= 0.6 that the safe part forbids (G !obs).  The barrier cannot
# enforce !obs (it is not the safety polytope), so the monitor must catch it: the safe
# automaton reads a bad prefix and the run stops with a violation (exit code 1).
name: reference_crosses_avoid
system: {model: paper}
initial_state: [0.0, 0.0]
trajectories:
  z1: {type: constant, point: [1.0, 1.0]}
regions:
  box: {type: box, bounds: {x1: [-5, 5], x2: [-5, 5]}}
  band: {type: box, bounds: {x1: [0.3, 0.6]}}
predicates:
  p1: {track: z1, epsilon: 0.2}
  inbox: {inside: box}
  obs: {inside: band}
specification:
  cosafe: F p1
  safe: G (inbox & !obs)
controller:
  name: barrier-actor-critic
  params: {Q: 100, rtol: 1.0e-4, atol: 1.0e-6}
simulation: {stage_time: 30, total_time: 60, hold_time: 1.0, horizon: 50}
