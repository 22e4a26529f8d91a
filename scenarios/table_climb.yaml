# The default scenario: the synthetic 0.65 m table-climbing demonstration retargeted to COMAN.
# The table COMAN climbs is 0.22 m high (depth and width scaled from the demonstration): the
# demonstration's table scaled by COMAN's leg length would be 0.362 m, on which the kneeling
# stages are out of reach of COMAN's knee range (flexion <= 1.92 rad); see docs/method.md.
name: table_climb
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  floor_z: 0.0
  friction: 0.5
  table: {height: 0.22, front_x: 0.25, depth: scaled, width: scaled}
planner:
  solver: ipopt
  transitions: true
# The motion between the stances is off here: planned, it stops at stage2->stage3/swing:l_knee (the
# right elbow would have to leave the table while the left knee comes up onto the table edge). With
# planner.contact_slack: 0.005 all 18 segments plan, but then the knees sink into the table edge, four
# postures slip in the PyBullet hold and the executed motion falls in stage3->stage4 (docs/motion.md).
# climb run shift_weight and climb run hands_on_table plan and execute theirs.
motion:
  enabled: false
outputs:
  directory: ../out/table_climb
