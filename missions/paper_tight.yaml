# The paper's example (Section V) with a tighter tolerance.
#
# With eps = 0.6 the predicate p1 already holds near the origin (||z1|| = 0.5 < eps), so reaching
# it says little.  No controller tracks z1 exactly (x1 is not actuated): a steady error of about
# 0.37 in norm remains (docs/theory/known-answers.md, "3. The paper's example (Section V)").  eps =
# 0.45 lies between the two: the origin is no longer good enough, the achievable error still is.
# OURS, like every value marked so below.  z1 is written here as a circle (same reference as the
# linear form in paper_example.yaml).
name: paper_tight

system:
  states: [x1, x2]
  inputs: [u]
  f: ["-x1 + x2", "-0.5*x1 - 0.5*x2*(1 - (cos(2*x1) + 2)**2)"]
  g: ["0", "cos(2*x1) + 2"]         # one input: a flat list of n entries is allowed

initial_state: {x1: 1.0, x2: -1.0}  # OURS

trajectories:
  z1:                               # 0.5 [sin 0.5t, cos 0.5t] = 0.5 [cos(pi/2 - 0.5t), sin(pi/2 - 0.5t)]
    type: circle
    center: [0, 0]
    radius: 0.5
    omega: -0.5                     # clockwise
    phase: "pi/2"
  z2:                               # OURS: as in paper_example.yaml (holding it needs u = 0);
    type: constant                  # 1.06 from the circle, so with eps = 0.45 the two
    point: [-1.0985, -1.0985]       # eps-balls never meet: p1 and p2 really are exclusive

regions:
  box30:
    type: polytope                  # the same box as in paper_example.yaml, written as A x
    A: [[1, 0], [0, 1]]
    lower: [-30, -30]
    upper: [30, 30]

predicates:
  p1: {track: z1, epsilon: 0.45}    # OURS: tighter than the paper's 0.6
  p2: {track: z2, epsilon: 0.45}    # OURS
  p3: {inside: box30}

specification:
  cosafe: "F p2 & (!p2 U p1)"
  safe: "G p3"

controller:
  name: barrier-actor-critic
  params:
    Q: 800                          # the paper; other parameters: the controller's defaults

simulation:                         # OURS
  stage_time: 80
  total_time: 250
  hold_time: 5
  horizon: 100
  seed: 0
