# Regulation only: drive the paper's plant to a fixed point, then to a second one, inside a box.
# The plant can only hold points with x1 = x2 (x1' = -x1 + x2 is not actuated), so both targets
# lie on that line.  All values are OURS.
name: regulation

system:
  states: [x1, x2]
  inputs: [u]
  parameters:
    a: 0.5                          # the paper's 0.5 coefficients, named
  f:
    - "-x1 + x2"
    - "-a*x1 - a*x2*(1 - (cos(2*x1) + 2)**2)"
  g:
    - ["0"]
    - ["cos(2*x1) + 2"]

initial_state: [2.0, -2.0]

trajectories:
  first:  {type: constant, point: [1.0, 1.0]}
  second: {type: constant, point: {x1: -1.0, x2: -1.0}}

regions:
  box:
    type: box
    bounds:
      x1: [-5, 5]
      x2: [-5, 5]

predicates:
  at_first:  {track: first, epsilon: 0.2}
  at_second: {track: second, epsilon: 0.2}
  safe_box:  {inside: box}

specification:
  cosafe: "F (at_first & F at_second)"
  safe: "G safe_box"

controller:
  name: barrier-actor-critic
  params:
    Q: 100                          # OURS

simulation:
  stage_time: 40
  total_time: 100
  hold_time: 5
  horizon: 50
  seed: 1
