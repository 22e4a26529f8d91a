# The demonstration on its own table scaled to COMAN by leg length: 0.362 m (the paper's setting).
# Not climbed yet: the plan stops at stage 3 (kneeling on the table is out of COMAN's knee range at
# this height; stepping the left foot up instead leaves the right foot 5.5 cm off the floor with the
# elbows down). Adapting the contact sequence is issue 13's work; docs/method.md. With the knees'
# pad contact and table_climb.yaml's collision slacks, stance 3 stops at its look-ahead knot (the
# right foot cannot be unloaded in place); 0.32 and 0.34 m plan and hold (docs/sweeps.md).
name: table_climb_scaled
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: scaled, front_x: 0.25, depth: scaled, width: scaled}
motion:
  enabled: false
outputs:
  directory: ../out/table_climb_scaled
