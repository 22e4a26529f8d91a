# COMAN for the climbing toolbox: what the planner needs beyond the URDF.
# Lengths [m], angles [rad], torques [N m]. Frame names are frames of coman.urdf.
name: coman
urdf: coman.urdf            # generated from model.yaml by `climb urdf robots/coman/model.yaml`
model_table: model.yaml
base_frame: base_link

# Kinematic chains: root link -> tip link (the root must be an ancestor of the tip); group: leg | arm |
# torso decides the task group of the chain's contacts (legs vs arms priorities; the torso counts with the arms).
chains:
  torso:     {root: Waist,    tip: DWYTorso,  group: torso}
  left_leg:  {root: Waist,    tip: LFoot,     group: leg}
  right_leg: {root: Waist,    tip: RFoot,     group: leg}
  left_arm:  {root: DWYTorso, tip: LSoftHand, group: arm}
  right_arm: {root: DWYTorso, tip: RSoftHand, group: arm}

# Contact sites. kind: surface (flat contact, forces at the corner `points`) or point (one
# point force at `frame`). precedence ranks sites of one chain (wrist 0 < elbow 1 < shoulder 2;
# foot 0 < knee 1 < hip 2): when two sites of a chain are active together the one of higher
# precedence gets soft weight 1, the other 0.1. support_mass is the frame whose horizontal
# position the stability cost compares with the contact (hip over foot, shoulder over hand).
# grip_force [N]: a palm on a box the scenario lists in environment.grasp closes around it and may
# pull and twist, each corner carrying at most grip_force / 4 in any direction. COMAN's upstream
# description has no hand model and no grip figure: 120 N (about 40 % of its weight) is a
# placeholder, like its torque limits; a scenario's grasps are judged against it.
contact_sites:
  l_foot:  {chain: left_leg,  frame: l_sole,  kind: surface, precedence: 0, support_mass: l_hip,
            points: [l_foot_upper_left_link, l_foot_upper_right_link, l_foot_lower_right_link, l_foot_lower_left_link]}
  r_foot:  {chain: right_leg, frame: r_sole,  kind: surface, precedence: 0, support_mass: r_hip,
            points: [r_foot_upper_left_link, r_foot_upper_right_link, r_foot_lower_right_link, r_foot_lower_left_link]}
  l_knee:  {chain: left_leg,  frame: l_knee,  kind: point,   precedence: 1, support_mass: l_hip}
  r_knee:  {chain: right_leg, frame: r_knee,  kind: point,   precedence: 1, support_mass: r_hip}
  l_hand:  {chain: left_arm,  frame: l_palm,  kind: surface, precedence: 0, support_mass: l_shoulder,
            points: [l_palm_upper_left, l_palm_upper_right, l_palm_lower_right, l_palm_lower_left], grip_force: 120}
  r_hand:  {chain: right_arm, frame: r_palm,  kind: surface, precedence: 0, support_mass: r_shoulder,
            points: [r_palm_upper_left, r_palm_upper_right, r_palm_lower_right, r_palm_lower_left], grip_force: 120}
  l_elbow: {chain: left_arm,  frame: l_elbow, kind: point,   precedence: 1, support_mass: l_shoulder}
  r_elbow: {chain: right_arm, frame: r_elbow, kind: point,   precedence: 1, support_mass: r_shoulder}

# Torque limits [N m]. The upstream efforts (50 N m, 5 N m at the forearm and wrists) are
# placeholders ("Velocity and effort limits are fake!" says the upstream file); they are the
# defaults here, and a scenario may override them.
torque_limits:
  default: urdf_effort
  overrides: {}

# Home posture: standing, knees slightly bent, soles on z = 0.
home:
  base: {position: [0.0, 0.0, 0.50829242], quaternion: [0.0, 0.0, 0.0, 1.0]}
  joints: {LHipSag: -0.2, LKneeSag: 0.4, LAnkSag: -0.2, RHipSag: -0.2, RKneeSag: 0.4, RAnkSag: -0.2,
           LElbj: -0.3, RElbj: -0.3, LShLat: 0.1, RShLat: -0.1}

# Demonstration marker -> contact site (toolbox.demo.retarget).
demonstration_markers: {l_ankle: l_foot, r_ankle: r_foot, l_knee: l_knee, r_knee: r_knee,
                        l_wrist: l_hand, r_wrist: r_hand, l_elbow: l_elbow, r_elbow: r_elbow}
