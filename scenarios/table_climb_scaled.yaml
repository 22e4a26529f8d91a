# The demonstration on its own table scaled to COMAN by leg length: 0.362 m (the paper's setting),
# with the default scenario's settings (scenarios/table_climb.yaml). Not climbed (2026-12-17,
# docs/method.md): all 13 postures plan as demonstrated (kneeling included, since the planner's
# warm_small_mu attempt), pass the statics check and hold in PyBullet; the motion plans its first
# 12 segments (standing to kneeling on the left knee, then the weight shift off the right foot) and
# stops at stage3->stage4/swing:r_knee (the right knee onto the table): iteration budget spent
# (motion.max_iterations 2000), worst row collision.table@k39[RLowLeg#2] 1e-3 m. Motion-driven
# adaptation: step_up (the right foot instead) spends the budget in swing:r_foot; with elbows_up as
# well the motion fails earlier (stage2->stage3/swing:l_knee); the original attempt is kept.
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
