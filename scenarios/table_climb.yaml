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
  # collision spheres of a link in contact may come 5 mm closer to its surface than their radius
  # (default 3 mm): kneeling, the shin hangs against the table's front edge, and with stance 3 planned
  # at 3 mm the swing of the left knee onto the table is infeasible (the right elbow would lift 2.4 cm)
  contact_slack: 0.005
motion:
  enabled: true
  # the same in the segments, 8 mm (default 5 mm): at 5 mm the right knee's swing in stage3->stage4
  # needs the left shin 0.3 mm further into the edge and Ipopt reports it infeasible
  contact_slack: 0.008
outputs:
  directory: ../out/table_climb
