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
motion:
  enabled: true
outputs:
  directory: ../out/table_climb
