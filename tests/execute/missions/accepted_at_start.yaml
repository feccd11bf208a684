# Accepted by the first letter: x0 = z1(0) is within eps of the circle, and the co-safe part is
# F p1, so no stage runs and the hold phase starts at t = 0 with a fresh controller.  The hold
# deploys the LQR warm start (no learning) with the model-based hold; it used to learn there,
# with exploration (28 events in 59 solver steps, and the state left eps of the circle).
name: accepted_at_start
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

initial_state: [0.0, 0.5]

trajectories:
  z1:                               # z1(t) = 0.5 [sin 0.5t, cos 0.5t]
    type: linear
    H: [[0, 0.5], [-0.5, 0]]
    z0: [0, 0.5]
  z2:                               # OURS: the paper omits the second target.  A fixed point on
    type: constant                  # x1 = x2 (the only points the plant can hold: x1' = -x1 + x2
    point: [-1.0985, -1.0985]       # is not actuated) where (cos 2a + 2)^2 = 2, so holding it
                                    # needs u = 0 and the learned tracker settles well inside eps
                                    # (at (-1.5, -1.5) the steady error is about eps itself).
                                    # Its eps-ball comes within 1.06 of the circle's centre-line;
                                    # p1 and p2 are declared exclusive (the paper's assumption).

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
  cosafe: "F p1"
  safe: "G p3"
  # exclusive: default, p1 and p2 are never true at the same time (the paper's assumption)

controller:
  name: barrier-actor-critic
  params:
    Q: 800                          # the paper: Q = 800 I
    # OURS (the paper leaves them open; these are also the controller's defaults):
    input_bound: 3                  # lambda: |u| < 3 always
    discount: 0.1                   # gamma > 0: needed to track a non-vanishing reference
    gamma1: 1                       # weight of the input cost
    beta: 0.3                       # trigger parameter, in (0, 1/sqrt 2)
    lipschitz: auto                 # L of the policy, estimated numerically (about 63 here)
    critic_rate: 10
    actor_rate: 0.5
    init: lqr                       # warm start from the discounted Riccati equation
    exploration: {amplitude: 1, until: 50}   # probing signal, switched off after 50 s

simulation:                         # OURS
  stage_time: 60
  total_time: 200
  hold_time: 3
  horizon: 100
  seed: 0
