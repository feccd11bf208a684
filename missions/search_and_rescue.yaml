# A planar robot (double integrator, states px py vx vy, inputs ax ay) flies a search orbit,
# then goes to the charging station, then returns to base, always inside the arena.
# All values are OURS.
name: search_and_rescue
description: Search orbit, then charging station, then base, inside the arena.

system:
  model: double_integrator_2d

initial_state: {px: -7.0, py: -7.0, vx: 0.0, vy: 0.0}

trajectories:
  orbit:                            # px = 3 cos(0.2 t), py = 3 sin(0.2 t); the velocity states
    type: circle                    # follow: vx = -0.6 sin(0.2 t), vy = 0.6 cos(0.2 t)
    center: [0, 0]
    radius: 3
    omega: 0.2
    states: [px, py]                # (the default: the first two states)
    # velocities: [vx, vy]          # (the default: vX for each position pX)
  station:
    type: constant
    point: {px: 6.0, py: 4.0, vx: 0.0, vy: 0.0}
  home:
    type: constant
    point: {px: -6.0, py: -6.0, vx: 0.0, vy: 0.0}

regions:
  arena:                            # positions and velocities bounded: A = I has full column rank
    type: box                       # (with |v| <= 3 the run from the orbit to the station met the
    bounds:                         # velocity wall at t = 30 s; |v| <= 5 leaves room)
      px: [-10, 10]
      py: [-10, 10]
      vx: [-5, 5]
      vy: [-5, 5]

predicates:
  search: {track: orbit, epsilon: 0.5, states: [px, py]}
  charge: {track: station, epsilon: 0.3, states: [px, py]}
  base:   {track: home, epsilon: 0.3, states: [px, py]}
  inside_arena: {inside: arena}

specification:
  cosafe: "F (search & F (charge & F base))"
  safe: "G inside_arena"
  # default: search, charge and base are pairwise exclusive (the orbit passes 4.2 from the
  # station and 5.5 from home, so their tolerance discs never meet)

controller:
  name: barrier-actor-critic
  params:
    Q: 10                           # OURS, placeholder

simulation:
  stage_time: 60
  total_time: 240
  hold_time: 5
  horizon: 120
  seed: 0
