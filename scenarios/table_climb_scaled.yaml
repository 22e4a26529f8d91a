# The demonstration on its own table scaled to COMAN by leg length: 0.362 m (the paper's setting),
# with the default scenario's settings (scenarios/table_climb.yaml). Not climbed (2026-12-14;
# docs/method.md, docs/sweeps.md): stance 3 (left knee onto the table) does not plan as
# demonstrated, nor adapted (planner.adaptation: step_up, then elbows_up): every attempt fails at
# the stance's look-ahead knot, which unloads the right foot in place. With planner.lookahead false
# every posture plans and passes the statics check, but stance 3 slips 9.3 mm in the PyBullet hold,
# transition3_4 (right foot lifted) falls and the motion's stage3->stage4 shift is infeasible.
name: table_climb_scaled
robot: ../robots/coman
demonstration:
  file: demos/table_climb.mcap
environment:
  friction: 0.5
  table: {height: scaled, front_x: 0.25, depth: scaled, width: scaled}
planner:
  contact_slack: 0.005
motion:
  enabled: true
  contact_slack: 0.008
outputs:
  directory: ../out/table_climb_scaled
