# Variant: the same demonstration on a lower (0.20 m) table, with every planner and motion setting
# at its default. With them the motion's stage2->stage3/swing:l_knee fails (its coarse path needs
# 84 knots under the speed limits, motion.max_knots is 80) and via_stance inserts stage3_via, which
# lifts the left foot and the right elbow first. The right knee's swing of stage3->stage4 then
# starts with the right foot 6 mm from the table's front face, and its coarse problem ends with the
# foot's corner stuck inside the table: motion.push_out solves it again with the push-out rows
# (docs/motion.md). The climb then plans all 22 segments and executes (docs/sweeps.md).
# tests/test_untuned_scenarios.py plans, checks and executes it.
name: table_climb_low
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: 0.20, front_x: 0.25, depth: scaled, width: scaled}
outputs:
  directory: ../out/table_climb_low
