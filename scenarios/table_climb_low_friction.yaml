# Variant: the default climb (0.22 m table) at a low friction coefficient, 0.35 instead of 0.5, with
# every planner and motion setting at its default (issue "Any scenario climbs with the defaults").
name: table_climb_low_friction
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  floor_z: 0.0
  friction: 0.35
  table: {height: 0.22, front_x: 0.25, depth: scaled, width: scaled}
motion:
  enabled: true
outputs:
  directory: ../out/table_climb_low_friction
