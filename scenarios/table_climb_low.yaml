# Variant: the same demonstration on a lower (0.20 m) table.
name: table_climb_low
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: 0.20, front_x: 0.25, depth: scaled, width: scaled}
outputs:
  directory: ../out/table_climb_low
