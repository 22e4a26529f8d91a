# The real CMU step-ladder climb (subject 01, trial 03; BVH excerpt in demos/) retargeted to COMAN.
# The ladder's boxes are the demonstration's (side file: three steps, four hand holds measured
# from the rests), scaled by COMAN's leg length (s = 0.591: steps 0.16, 0.31, 0.45 m high). The
# treads are deepened to 0.26 m: scaled, they are 0.083 m deep, shorter than COMAN's 0.2 m sole,
# and the first stance with a foot on a step is infeasible (measured: stage1
# Infeasible_Problem_Detected with the plain scaled ladder). The hands grasp the holds (the
# climber hangs on one hand while a foot moves): with palms that only press, stance stage5's
# look-ahead knot did not solve (main 953a5b7: Maximum_Iterations_Exceeded).
name: step_ladder_cmu
robot: ../robots/coman
demonstration:
  file: demos/step_ladder_cmu.bvh          # side file step_ladder_cmu.demo.yaml, tags step_ladder_cmu.tags.yaml
  # side: {markers: {l_ankle: LeftFoot, r_ankle: RightFoot}}   # overrides of side-file keys
environment:
  floor_z: 0.0
  friction: 0.8
  boxes:
    scaled: {front_x: 0.25, min_depth: {step1: 0.26, step2: 0.26, step3: 0.26}}
  grasp: [r_hold1, r_hold2, l_hold1, l_hold2]   # the climber holds on to the ladder: the hands grasp
planner:
  solver: ipopt
  transitions: true
outputs:
  directory: ../out/step_ladder_cmu
