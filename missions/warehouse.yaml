# A warehouse robot (double integrator: positions px py, velocities vx vy, accelerations ax ay)
# picks at shelf A, then at shelf B, then drops off at the dock, never touching a shelf.
# The shelves are obstacles of the workspace: the planner routes through the aisles (convex
# cells of the free space), and each stage's safe set is an obstacle-free rectangle along the
# route, so the barrier keeps the robot off the shelves instead of only watching them.  All values are OURS.
name: warehouse
description: Pick at A, then at B, then drop off at the dock, through the aisles.

system:
  model: double_integrator_2d

initial_state: {px: -8.0, py: -6.0, vx: 0.0, vy: 0.0}

workspace:
  states: [px, py]
  bounds: {px: [-10, 10], py: [-8, 8]}
  clearance: 0.3                    # shelves inflated by 0.3 (the robot's radius, say)
  obstacles:
    shelf_1: {box: {px: [-6, -4], py: [-5, 5]}}
    shelf_2: {box: {px: [-1, 1], py: [-5, 5]}}
    shelf_3: {box: {px: [4, 6], py: [-5, 5]}}
    pillar: {polygon: [[7.5, -7], [8.5, -7], [8.5, -6], [7.5, -6]]}

regions:
  floor:                            # the velocity bounds hold in every stage (other rows)
    type: box
    bounds: {px: [-10, 10], py: [-8, 8], vx: [-4, 4], vy: [-4, 4]}
  shelf_a: {type: box, bounds: {px: [-3.5, -2], py: [1, 3]}}         # picking face of shelf 1
  shelf_b: {type: polygon, vertices: [[1.5, -3], [3, -3], [3, -1], [1.5, -1]]}
  dock: {type: polygon, vertices: [[7, 5.5], [9.5, 5.5], [9.5, 7.5], [7, 7.5]]}

predicates:
  on_floor: {inside: floor}
  pick_a: {inside: shelf_a}
  pick_b: {inside: shelf_b}
  at_dock: {inside: dock}

specification:
  cosafe: "F (pick_a & F (pick_b & F at_dock))"
  safe: "G on_floor"

simulation:
  stage_time: 40
  total_time: 300
  hold_time: 2
  seed: 0
