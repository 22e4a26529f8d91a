# A feet-only step onto a 0.12 m box: COMAN stands, puts its left foot on the box, then its right
# (three stances, six motion segments, two of them in single support). Used by the slow tests as
# the single-support motion that must execute (issue "Execution as a robot would see it").
name: step_up
robot: ../robots/coman
environment:
  friction: 0.8
  table: {height: 0.12, front_x: 0.12, depth: 0.4, width: 0.8}
stages:
  - name: stand
    contacts:
      - {site: l_foot, surface: floor, reference: [0.0, 0.08, 0.0]}
      - {site: r_foot, surface: floor, reference: [0.0, -0.08, 0.0]}
  - name: left_up
    contacts:
      - {site: l_foot, surface: table, reference: [0.25, 0.08, 0.12]}
      - {site: r_foot, surface: floor, reference: null}
  - name: both_up
    contacts:
      - {site: l_foot, surface: table, reference: null}
      - {site: r_foot, surface: table, reference: [0.25, -0.08, 0.12]}
outputs:
  directory: ../out/step_up
