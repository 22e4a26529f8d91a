# Written by make_step_ladder_cmu.py (do not edit by hand; edit the script and re-run).
# The ladder (steps, hand holds) is measured from where the feet and hands rest.
source: cmu_01_03_climb_step_ladder.bvh, frames 270-929 every 2
attribution: 'CMU Graphics Lab Motion Capture Database, subject 01, trial 03 ''climb
  step ladder, hang on bar'' (mocap.cs.cmu.edu; the database was created with funding
  from NSF EIA-0196217); BVH conversion from the assimp repository, test/models/BVH/01_03.bvh.
  Excerpt: the first climb.'
license: 'CMU: free for use in research and commercial projects'
markers:
  l_ankle: LeftToeBase
  r_ankle: RightToeBase
  l_knee: LeftLeg
  r_knee: RightLeg
  l_hip: LeftUpLeg
  r_hip: RightUpLeg
  l_wrist: LeftHand
  r_wrist: RightHand
  l_elbow: LeftForeArm
  r_elbow: RightForeArm
  l_shoulder: LeftArm
  r_shoulder: RightArm
  head: Head
units: 0.056444444
up_axis: y
forward_axis: x
floor_z: 0.0
obstacles:
- name: step1
  center:
  - -1.234
  - 0.535
  - 0.257
  size:
  - 0.14
  - 0.437
  - 0.03
- name: step2
  center:
  - -1.058
  - 0.535
  - 0.51
  size:
  - 0.14
  - 0.437
  - 0.03
- name: step3
  center:
  - -0.933
  - 0.535
  - 0.748
  size:
  - 0.14
  - 0.437
  - 0.03
- name: r_hold1
  center:
  - -0.999
  - 0.31
  - 0.902
  size:
  - 0.2
  - 0.2
  - 0.03
- name: r_hold2
  center:
  - -0.685
  - 0.342
  - 1.425
  size:
  - 0.2
  - 0.2
  - 0.03
- name: l_hold1
  center:
  - -0.883
  - 0.7
  - 1.108
  size:
  - 0.2
  - 0.2
  - 0.03
- name: l_hold2
  center:
  - -0.684
  - 0.793
  - 1.429
  size:
  - 0.2
  - 0.2
  - 0.03
marker_offsets:
  l_ankle: 0.058
  r_ankle: 0.058
  l_wrist: 0.04
  r_wrist: 0.04
subject_height: 1.48
leg_length: 0.875
tagging:
  rest_speed: 0.25
  height_tol: 0.04
  min_rest_s: 0.25
  window_s: 0.2
  bridge_s: 0.2
  parts:
  - l_ankle
  - r_ankle
  - l_wrist
  - r_wrist
events: step_ladder_cmu.tags.yaml
