# A climb onto a 0.20 m table on hands and knees, written as explicit stages (no demonstration):
# COMAN stands, puts both hands on the table, then its left knee, then its right knee. Every
# planner and motion setting is the default (issue "Any scenario climbs with the defaults").
name: hands_and_knees
robot: ../robots/coman
environment:
  friction: 0.5
  table: {height: 0.20, front_x: 0.25, depth: 0.45, width: 0.8}
stages:
  - name: stand
    contacts:
      - {site: l_foot, surface: floor, reference: [0.11, 0.08, 0.0]}
      - {site: r_foot, surface: floor, reference: [0.11, -0.08, 0.0]}
  - name: hands_on
    contacts:
      - {site: l_foot, surface: floor, reference: null}
      - {site: r_foot, surface: floor, reference: null}
      - {site: l_hand, surface: table, reference: [0.55, 0.16, 0.20]}
      - {site: r_hand, surface: table, reference: [0.55, -0.16, 0.20]}
  - name: left_knee_up
    contacts:
      - {site: r_foot, surface: floor, reference: null}
      - {site: l_hand, surface: table, reference: null}
      - {site: r_hand, surface: table, reference: null}
      - {site: l_knee, surface: table, reference: [0.33, 0.07, 0.20]}
  - name: right_knee_up
    contacts:
      - {site: l_hand, surface: table, reference: null}
      - {site: r_hand, surface: table, reference: null}
      - {site: l_knee, surface: table, reference: null}
      - {site: r_knee, surface: table, reference: [0.33, -0.07, 0.20]}
outputs:
  directory: ../out/hands_and_knees
