# The example of Section V of the paper ("Temporal-Logic-Based Intermittent, Optimal, and Safe
# Continuous-Time Learning for Trajectory Tracking").
#
# From the paper: the plant f, g; z1 = 0.5 [sin 0.5t, cos 0.5t]; eps = 0.6; the safe zone
# p3 = {|x_i| <= 30} (A = I, r = 0); Q = 800 I; cosafe F p2 & (!p2 U p1); safe G p3.
# Everything marked OURS is left open by the paper and chosen here.
name: paper_example
description: >
  Track z1 (a circle of radius 0.5) until within eps, then reach the second target z2,
  always inside the box |x_i| <= 30.

system:
  name: paper plant (Vamvoudakis & Lewis 2010)
  states: [x1, x2]
  inputs: [u]
  f:
    - "-x1 + x2"
    - "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"
  g:                      # one input: n rows of one entry
    - ["0"]
    - ["cos(2*x1) + 2"]

initial_state: [1.0, -1.0]          # OURS (the paper gives no initial state)

trajectories:
  z1:                               # z1(t) = 0.5 [sin 0.5t, cos 0.5t]
    type: linear
    H: [[0, 0.5], [-0.5, 0]]
    z0: [0, 0.5]
  z2:                               # OURS: the paper omits the second target. A fixed point with
    type: constant                  # x1 = x2 (the only points the plant can hold: x1' = -x1 + x2
    point: [-1.5, -1.5]             # is not actuated), 1.6 away from the circle, so that the
                                    # eps-balls of p1 and p2 never meet (they are exclusive)

regions:
  box30:                            # A = I, r = 0, c = -30, C = 30
    type: box
    bounds:
      x1: [-30, 30]
      x2: [-30, 30]

predicates:
  p1: {track: z1, epsilon: 0.6}
  p2: {track: z2, epsilon: 0.6}     # OURS: same tolerance as p1
  p3: {inside: box30}

specification:
  cosafe: "F p2 & (!p2 U p1)"
  safe: "G p3"
  # exclusive: default, p1 and p2 are never true at the same time (the paper's assumption)

controller:
  name: barrier-actor-critic
  params:
    Q: 800                          # the paper: Q = 800 I
    # everything else: the controller's defaults (input_bound = lambda, discount = gamma,
    # gamma1, beta, learning rates...), OURS until the controller team reports tuned values

simulation:                         # OURS
  stage_time: 60
  total_time: 200
  hold_time: 5
  horizon: 100
  seed: 0
