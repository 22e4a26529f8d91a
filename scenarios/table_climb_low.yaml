# Variant: the same demonstration on a lower (0.20 m) table.
name: table_climb_low
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: 0.20, front_x: 0.25, depth: scaled, width: scaled}
# The motion between the stances is off here: planned, it stops at stage2->stage3/place:l_knee
# and stage3->stage4/shift (no posture unloads the right foot in place with the left shin clear of the
# table; docs/motion.md). climb run shift_weight and climb run hands_on_table plan and execute theirs.
motion:
  enabled: false
outputs:
  directory: ../out/table_climb_low
