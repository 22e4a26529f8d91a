# Variant: the same demonstration on a lower (0.20 m) table.
name: table_climb_low
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: 0.20, front_x: 0.25, depth: scaled, width: scaled}
# The motion between the stances is off here. With it on (nothing else set) the first
# stage2->stage3/swing:l_knee fails (80 knots; its coarse path needs 84 under the speed limits) and
# via_stance inserts a stance before stage3 that lifts the left foot and the right-arm contact the
# failed solve violates most: lifting the right hand, the climb planned all 22 segments and executed
# (7.5 / 7.2 mm, 452 s); lifting the right elbow (two runs of 2026-12-22), the right knee's swing of
# stage3->stage4 then fails (coarse problem infeasible, then 180 s) and climb run exits 1 after
# 10-13 minutes (docs/motion.md). tests/test_low_table.py plans and holds its postures.
motion:
  enabled: false
outputs:
  directory: ../out/table_climb_low
