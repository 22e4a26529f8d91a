# The shortest motion: COMAN standing on both feet shifts its weight onto the left foot and lifts
# the right one (a shift segment, then a swing). Used by the tests as the small planned-and-
# executed motion; a quick way to look at the controller: climb run shift_weight.
name: shift_weight
robot: ../robots/coman
environment:
  friction: 0.8
  table: {height: 0.22, front_x: 0.6, depth: 0.45, width: 0.8}
stages:
  - name: stand
    contacts:
      - {site: l_foot, surface: floor, reference: [0.0, 0.08, 0.0]}
      - {site: r_foot, surface: floor, reference: [0.0, -0.08, 0.0]}
  - name: left_foot
    contacts:
      - {site: l_foot, surface: floor, reference: null}
planner:
  stability_margin: 0.02
outputs:
  directory: ../out/shift_weight
