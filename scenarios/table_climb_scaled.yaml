# The demonstration on its own table scaled to COMAN by leg length: 0.362 m (the paper's setting),
# with the default scenario's settings (scenarios/table_climb.yaml). Climbed and executed with the
# defaults (2026-12-24, friction margin 0.1; docs/sweeps.md, tests/test_scaled_table.py): all 13
# postures plan as demonstrated; the motion's right-knee swing of stage3->stage4 fails (coarse
# problem infeasible), arrive_unloaded re-plans stance 4 and the swing fails again (180 s budget,
# the right elbow and left hand off their places), via_stance inserts stage4_via (the right foot,
# right elbow and left hand lifted), and the motion then plans (25 segments, 15 postures) and
# executes in PyBullet (worst base deviation 9.2 mm, final 6.6 mm; 508 s).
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
