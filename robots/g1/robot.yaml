# Unitree G1 (29 joints, 33.3 kg), from the URDF the `example-robot-data` wheel installs
# (BSD-3-Clause; `pip install -e ".[robots]"`); nothing of it is copied here. Lengths [m], angles
# [rad], torques [N m]. The URDF has no sole, palm, knee or elbow frames: `frames:` adds them (massless
# links on fixed joints, in their parent link's frame; docs/robot-model.md, "Adding a robot").
name: g1
urdf: {package: example-robot-data, path: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf, extra: robots}
base_frame: pelvis
# G1's collision geometry is meshes (and cylinders at the shoulders), which the planner's collision
# model cannot use: two spheres per such link, fitted to it (every surface point covered)
collision_spheres: collision_spheres.yaml

frames:
  # soles: the plane of the URDF's four foot spheres (centres 0.03 below the ankle roll link,
  # radius 0.005), corners at those centres; z up, into the foot
  l_sole:             {parent: left_ankle_roll_link,  xyz: [0.035, 0.0, -0.035]}
  l_foot_toe_left:    {parent: left_ankle_roll_link,  xyz: [0.12, 0.03, -0.035]}
  l_foot_toe_right:   {parent: left_ankle_roll_link,  xyz: [0.12, -0.03, -0.035]}
  l_foot_heel_right:  {parent: left_ankle_roll_link,  xyz: [-0.05, -0.025, -0.035]}
  l_foot_heel_left:   {parent: left_ankle_roll_link,  xyz: [-0.05, 0.025, -0.035]}
  r_sole:             {parent: right_ankle_roll_link, xyz: [0.035, 0.0, -0.035]}
  r_foot_toe_left:    {parent: right_ankle_roll_link, xyz: [0.12, 0.03, -0.035]}
  r_foot_toe_right:   {parent: right_ankle_roll_link, xyz: [0.12, -0.03, -0.035]}
  r_foot_heel_right:  {parent: right_ankle_roll_link, xyz: [-0.05, -0.025, -0.035]}
  r_foot_heel_left:   {parent: right_ankle_roll_link, xyz: [-0.05, 0.025, -0.035]}
  # palms: the rubber hand's inner face (towards the body with the arms at the sides: -y of the
  # left hand's link, +y of the right's; the hand mesh spans y -0.048..0.019 on the left), z the
  # inward normal (+y of the left hand's link); corners 8 cm along the hand (x), 6 cm across (z)
  l_palm:             {parent: left_rubber_hand,  xyz: [0.07, -0.04, 0.01], rpy: [-1.5707963, 0.0, 0.0]}
  l_palm_upper_left:  {parent: left_rubber_hand,  xyz: [0.11, -0.04, -0.02]}
  l_palm_upper_right: {parent: left_rubber_hand,  xyz: [0.11, -0.04, 0.04]}
  l_palm_lower_right: {parent: left_rubber_hand,  xyz: [0.03, -0.04, 0.04]}
  l_palm_lower_left:  {parent: left_rubber_hand,  xyz: [0.03, -0.04, -0.02]}
  r_palm:             {parent: right_rubber_hand, xyz: [0.07, 0.04, 0.01], rpy: [1.5707963, 0.0, 0.0]}
  r_palm_upper_left:  {parent: right_rubber_hand, xyz: [0.11, 0.04, 0.04]}
  r_palm_upper_right: {parent: right_rubber_hand, xyz: [0.11, 0.04, -0.02]}
  r_palm_lower_right: {parent: right_rubber_hand, xyz: [0.03, 0.04, -0.02]}
  r_palm_lower_left:  {parent: right_rubber_hand, xyz: [0.03, 0.04, 0.04]}
  # knees: the front of the knee link at the joint (its mesh reaches x = 0.064); elbows: below the
  # elbow link, where the forearm rests (its mesh reaches z = -0.045)
  l_knee:             {parent: left_knee_link,   xyz: [0.06, 0.0, 0.0]}
  r_knee:             {parent: right_knee_link,  xyz: [0.06, 0.0, 0.0]}
  l_elbow:            {parent: left_elbow_link,  xyz: [-0.01, 0.0, -0.04]}
  r_elbow:            {parent: right_elbow_link, xyz: [-0.01, 0.0, -0.04]}

chains:
  torso:     {root: pelvis,     tip: torso_link,            group: torso}
  left_leg:  {root: pelvis,     tip: left_ankle_roll_link,  group: leg}
  right_leg: {root: pelvis,     tip: right_ankle_roll_link, group: leg}
  left_arm:  {root: torso_link, tip: left_rubber_hand,      group: arm}
  right_arm: {root: torso_link, tip: right_rubber_hand,     group: arm}

contact_sites:
  l_foot:  {chain: left_leg,  frame: l_sole,  kind: surface, precedence: 0, support_mass: left_hip_pitch_link,
            points: [l_foot_toe_left, l_foot_toe_right, l_foot_heel_right, l_foot_heel_left]}
  r_foot:  {chain: right_leg, frame: r_sole,  kind: surface, precedence: 0, support_mass: right_hip_pitch_link,
            points: [r_foot_toe_left, r_foot_toe_right, r_foot_heel_right, r_foot_heel_left]}
  l_knee:  {chain: left_leg,  frame: l_knee,  kind: point,   precedence: 1, support_mass: left_hip_pitch_link}
  r_knee:  {chain: right_leg, frame: r_knee,  kind: point,   precedence: 1, support_mass: right_hip_pitch_link}
  l_hand:  {chain: left_arm,  frame: l_palm,  kind: surface, precedence: 0, support_mass: left_shoulder_pitch_link,
            points: [l_palm_upper_left, l_palm_upper_right, l_palm_lower_right, l_palm_lower_left]}
  r_hand:  {chain: right_arm, frame: r_palm,  kind: surface, precedence: 0, support_mass: right_shoulder_pitch_link,
            points: [r_palm_upper_left, r_palm_upper_right, r_palm_lower_right, r_palm_lower_left]}
  l_elbow: {chain: left_arm,  frame: l_elbow, kind: point,   precedence: 1, support_mass: left_shoulder_pitch_link}
  r_elbow: {chain: right_arm, frame: r_elbow, kind: point,   precedence: 1, support_mass: right_shoulder_pitch_link}

# the URDF's efforts: 88 / 139 N m at the hips and knees, 35 at the ankles, 25 at the shoulders and
# elbows, 5 at the wrists' pitch and yaw
torque_limits:
  default: urdf_effort
  overrides: {}

home:
  base: {position: [0.0, 0.0, 0.77917448], quaternion: [0.0, 0.0, 0.0, 1.0]}
  joints: {left_hip_pitch_joint: -0.2, left_knee_joint: 0.4, left_ankle_pitch_joint: -0.2,
           right_hip_pitch_joint: -0.2, right_knee_joint: 0.4, right_ankle_pitch_joint: -0.2,
           left_shoulder_roll_joint: 0.2, right_shoulder_roll_joint: -0.2, left_elbow_joint: 0.6, right_elbow_joint: 0.6}

demonstration_markers: {l_ankle: l_foot, r_ankle: r_foot, l_knee: l_knee, r_knee: r_knee,
                        l_wrist: l_hand, r_wrist: r_hand, l_elbow: l_elbow, r_elbow: r_elbow}
