# The demonstration on its own table scaled to COMAN by leg length: 0.362 m (the paper's setting),
# with the default scenario's settings (scenarios/table_climb.yaml). Climbed and executed
# (2026-12-17, docs/method.md, tests/test_scaled_table.py): all 13 postures plan as demonstrated;
# the motion's first plan stops at stage3->stage4/swing:r_knee (the right knee onto the table; from
# stance 4 the knee's place cannot start: its knot touching unloaded is infeasible there), the
# motion-driven adaptation arrive_unloaded
# re-plans stance 4 with its look-ahead knot unloading the knee (contacts as demonstrated), and the
# motion then plans (18 segments) and executes in PyBullet (worst base deviation 20 mm, final 10 mm).
name: table_climb_scaled
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: scaled, front_x: 0.25, depth: scaled, width: scaled}
motion:
  enabled: true
outputs:
  directory: ../out/table_climb_scaled
