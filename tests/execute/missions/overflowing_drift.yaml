# A drift that overflows a little away from the start (exp(exp(exp(px))) in vx'): the critic's
# regressors at the extrapolation points grow past what can be squared.  The diagnostics'
# eigenvalue solver raised LinAlgError there (an internal error, exit 3); the run must end as
# a diverged controller instead (exit 1, the last finite state in the verdict).
name: overflowing_drift
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  f: ["vx", "vy", "exp(exp(exp(px)))", "0"]
  g: [["0", "0"], ["0", "0"], ["1", "0"], ["0", "1"]]
initial_state: [-3, -3, 0, 0]
trajectories:
  goal: {type: constant, point: [3, 2, 0, 0]}
regions:
  arena: {type: box, bounds: {px: [-5, 5], py: [-5, 5]}}
predicates:
  at_goal: {track: goal, epsilon: 0.3}
  in_arena: {inside: arena}
specification:
  cosafe: "F at_goal"
  safe: "G in_arena"
controller:
  name: barrier-actor-critic
  params: {Q: 10, input_bound: 2}
simulation: {stage_time: 40, total_time: 60, hold_time: 5, horizon: 50, seed: 0}
