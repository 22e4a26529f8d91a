# Variant without a demonstration: explicit stages. COMAN stands in front of a 0.3 m table and
# puts both hands on it; references are world positions [m] (null: the planner chooses).
name: hands_on_table
robot: ../robots/coman
environment:
  friction: 0.6
  table: {height: 0.30, front_x: 0.25, depth: 0.45, width: 0.8}
stages:
  - name: stand
    contacts:
      - {site: l_foot, surface: floor, reference: [0.10, 0.08, 0.0]}
      - {site: r_foot, surface: floor, reference: [0.10, -0.08, 0.0]}
  - name: hands_on_table
    contacts:
      - {site: l_foot, surface: floor, reference: null}
      - {site: r_foot, surface: floor, reference: null}
      - {site: l_hand, surface: table, reference: [0.45, 0.15, 0.30]}
      - {site: r_hand, surface: table, reference: [0.45, -0.15, 0.30]}
outputs:
  directory: ../out/hands_on_table
