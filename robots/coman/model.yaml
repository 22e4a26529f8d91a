# COMAN (IIT) parameter table: the physical facts of the upstream description
# (joint origins, axes, limits [rad, N m, rad/s], link masses [kg], centres of mass [m] and
# inertias about the CoM [kg m^2]: ixx, ixy, ixz, iyy, iyz, izz) plus the project's own
# collision primitives and contact frames.  `climb urdf robots/coman/model.yaml` turns this
# table into robots/coman/coman.urdf; tests/test_modelgen.py checks that the committed URDF is current.
#
# Differences from the upstream file, on purpose:
#  - the root link is `Waist` (it carries mass, so PyBullet keeps the base dynamic); `base_link`
#    hangs off it at identity, so every upstream frame keeps its placement;
#  - every frame-only link gets an explicit zero inertial (PyBullet would give it 1 kg);
#  - collision geometry is spheres + boxes (no meshes), see `collision:`;
#  - contact and support-mass frames of our own, see `frames:`.
name: coman
root: Waist
links:
  Waist: {mass: 1.8008695, com: [-0.026391145, -0.00058216364, 0.052632312], inertia: [0.0051032982, -5.7170981e-05, 0.0016920543, 0.006241636, 1.7225949e-05, 0.0024517762]}
  DWL: {mass: 0.54588774, com: [0.00042999707, -0.0097650317, 0.033011157], inertia: [0.00097126578, -7.2101244e-07, 1.1440119e-06, 0.00074686706, -0.00017450917, 0.00062196235]}
  DWS: {mass: 0.75398402, com: [-0.0021273416, 0.0033575235, -0.0010076896], inertia: [0.00034093348, -6.2120042e-06, -1.3863473e-06, 0.00039581916, 1.443019e-06, 0.00037449753]}
  DWYTorso: {mass: 6.3617175, com: [-0.0358501, 1.8286043e-05, 0.117557148], inertia: [0.034089342, -9.8308572e-06, -0.0007564929, 0.030117357, 6.2443771e-06, 0.025296582]}
  RHipMot: {mass: 0.89258227, com: [-0.0003269678, -0.023587321, -0.00026496509], inertia: [0.00047672294, -3.9936567e-06, -2.4802574e-06, 0.0005458038, -3.3389575e-06, 0.0005126859]}
  RThighUpLeg: {mass: 1.0246101, com: [0.0012591632, -0.016896372, -0.058903336], inertia: [0.0009165719, -1.4449904e-06, -1.6685011e-05, 0.00104849584, 2.5492874e-05, 0.00068637197]}
  RThighLowLeg: {mass: 1.7001134, com: [0.00098720058, 0.00067037262, -0.075716843], inertia: [0.0038979546, 1.7802399e-06, 2.6403262e-05, 0.0039360845, 4.522711e-05, 0.00090218711]}
  RLowLeg: {mass: 1.4098179, com: [0.0024612666, -0.0053099614, -0.08598948], inertia: [0.0040604004, 1.1227206e-05, 1.2260973e-05, 0.004005652855, 0.00051899176, 0.0012414054]}
  RFootmot: {mass: 0.72992131, com: [0.00088067281, -0.00092224881, 0.00023038476], inertia: [0.00032034425, 7.6346303e-06, 2.5430158e-07, 0.00036584358, -3.6889276e-06, 0.00036065156]}
  RFoot: {mass: 0.66646684, com: [0.00969210464, -0.0090460227, -0.043062308], inertia: [0.0012944808, -9.2387693e-05, 0.00020080105, 0.0015851846, 0.00027599327, 0.0013326766]}
  LHipMot: {mass: 0.89258227, com: [-0.0003269678, 0.023587321, -0.00026496509], inertia: [0.00047672294, 3.9936567e-06, -2.4802574e-06, 0.0005458038, 3.3389575e-06, 0.0005126859]}
  LThighUpLeg: {mass: 1.0246101, com: [0.0012591632, 0.016896372, -0.058903336], inertia: [0.0009165719, 1.4449904e-06, -1.6685011e-05, 0.00104849584, -2.5492874e-05, 0.00068637197]}
  LThighLowLeg: {mass: 1.7001134, com: [0.00098720058, -0.00067037262, -0.075716843], inertia: [0.0038979546, -1.7802399e-06, 2.6403262e-05, 0.0039360845, -4.522711e-05, 0.00090218711]}
  LLowLeg: {mass: 1.4098179, com: [0.0024612666, 0.0053099614, -0.085989484], inertia: [0.0040604004, -1.1227206e-05, 1.2260973e-05, 0.004005652855, -0.00051899176, 0.0012414054]}
  LFootmot: {mass: 0.72992131, com: [0.00088067281, 0.00092224881, 0.00023038476], inertia: [0.00032034425, -7.6346303e-06, 2.5430158e-07, 0.00036584358, 3.6889276e-06, 0.00036065156]}
  LFoot: {mass: 0.66646684, com: [0.0096921046, 0.0090460227, -0.043062308], inertia: [0.0012944808, 9.2387693e-05, 0.00020080105, 0.0015851846, -0.00027599327, 0.0013326766]}
  RShp: {mass: 0.56782202, com: [0.0099500565, -0.038682024, 0.00016446924], inertia: [0.00078337456, 0.00019035768, -3.0037676e-06, 0.00063399921, 4.3840774e-06, 0.001008054]}
  RShr: {mass: 0.77683752, com: [-0.0038936743, 2.2022151e-06, -0.0048616005], inertia: [0.00045812904, -2.4111086e-07, 9.2521185e-06, 0.00043089204, -4.721695e-07, 0.00034174855]}
  RShy: {mass: 1.0462304, com: [0.0022714213, -0.0071091517, -0.057455221], inertia: [0.0030934574, 6.6702837e-05, 0.00030222291, 0.0029181573, -0.00052663661, 0.00080830389]}
  RElb: {mass: 0.63306933, com: [-0.00065553403, -0.00093464748, -0.00093101289], inertia: [0.00022599075, -2.637647e-07, -9.8007285e-06, 0.00027781302, -2.0435288e-06, 0.00021878992]}
  LShp: {mass: 0.56782202, com: [0.0099500565, 0.038682024, 0.00016446924], inertia: [0.00078337456, -0.00019035768, -3.0037676e-06, 0.00063399921, -4.3840774e-06, 0.001008054]}
  LShr: {mass: 0.77683752, com: [-0.0038936743, -2.2022151e-06, -0.0048616005], inertia: [0.00045812904, 2.4111086e-07, 9.2521185e-06, 0.00043089204, 4.721695e-07, 0.00034174855]}
  LShy: {mass: 1.0462304, com: [0.0022714213, 0.0071091517, -0.057455221], inertia: [0.0030934574, -6.6702837e-05, 0.00030222291, 0.0029181573, 0.00052663661, 0.00080830389]}
  LElb: {mass: 0.63306933, com: [-0.00065553403, 0.00093464748, -0.00093101289], inertia: [0.00022599075, 2.637647e-07, -9.8007285e-06, 0.00027781302, 2.0435288e-06, 0.00021878992]}
  LForearm: {mass: 0.93351655, com: [0.0, 0.0, -0.028200000000000003], inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]}
  LWrMot2: {mass: 0.26070556, com: [0.0, 0.0, 0.0], inertia: [0.000132, 0.0, 0.0, 0.000132, 0.0, 5.213e-05]}
  LWrMot3: {mass: 0.054007518, com: [0.0, 0.0, 0.0], inertia: [2.16e-05, 0.0, 0.0, 2.16e-05, 0.0, 2.16e-05]}
  RForearm: {mass: 0.93351655, com: [0.0, 0.0, -0.028200000000000003], inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]}
  RWrMot2: {mass: 0.26070556, com: [0.0, 0.0, 0.0], inertia: [0.000132, 0.0, 0.0, 0.000132, 0.0, 5.213e-05]}
  RWrMot3: {mass: 0.054007518, com: [0.0, 0.0, 0.0], inertia: [2.16e-05, 0.0, 0.0, 2.16e-05, 0.0, 2.16e-05]}
  RSoftHand: {mass: 0.3, com: [0.0, 0.0, 0.0], inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]}
  LSoftHand: {mass: 0.3, com: [0.0, 0.0, 0.0], inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]}
  imu_link: {mass: 0.01, com: [0.0, 0.0, 0.0], inertia: [1e-06, 0.0, 0.0, 1e-06, 0.0, 1e-06]}
joints:
  - {name: gaze_joint, type: fixed, parent: torso, child: gaze, xyz: [0.0, 0.0, 0.1]}
  - {name: base_joint, type: fixed, parent: Waist, child: base_link, xyz: [0.0, 0.0, 0.0]}
  - {name: torso_joint, type: fixed, parent: DWYTorso, child: torso, xyz: [-0.014976503999999998, 0.0, 0.15770847]}
  - {name: WaistLat, type: revolute, parent: Waist, child: DWL, xyz: [0.020281504, 0.0, 0.11912053], axis: [0.93969262078, 0.0, 0.34202014332], limit: [-0.5236, 0.5235, 50.0, 4.0]}
  - {name: WaistSag, type: revolute, parent: DWL, child: DWS, xyz: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], limit: [-0.3491, 0.8727, 50.0, 4.0]}
  - {name: WaistYaw, type: revolute, parent: DWS, child: DWYTorso, xyz: [0.0, 0.0, 0.04749999], axis: [0.0, 0.0, 1.0], limit: [-1.3963, 1.3962, 50.0, 4.0]}
  - {name: RHipSag, type: revolute, parent: Waist, child: RHipMot, xyz: [0.0, -0.023, 0.0], axis: [0.0, 1.0, 0.0], limit: [-1.9199, 0.7854, 50.0, 4.0]}
  - {name: RHipLat, type: revolute, parent: RHipMot, child: RThighUpLeg, xyz: [0.0, -0.0496, 0.0], axis: [1.0, 0.0, 0.0], limit: [-1.0472, 0.4363, 50.0, 4.0]}
  - {name: RHipYaw, type: revolute, parent: RThighUpLeg, child: RThighLowLeg, xyz: [0.0, 0.0, -0.1024], axis: [0.0, 0.0, 1.0], limit: [-0.8727, 0.8727, 50.0, 4.0]}
  - {name: RKneeSag, type: revolute, parent: RThighLowLeg, child: RLowLeg, xyz: [0.0, 0.0, -0.1234], axis: [0.0, 1.0, 0.0], limit: [-0.1745, 1.9199, 50.0, 4.0]}
  - {name: RAnkLat, type: revolute, parent: RLowLeg, child: RFootmot, xyz: [0.0, 0.0, -0.201], axis: [1.0, 0.0, 0.0], limit: [-0.6109, 0.6109, 50.0, 4.0]}
  - {name: RAnkSag, type: revolute, parent: RFootmot, child: RFoot, xyz: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], limit: [-1.2217, 1.2217, 50.0, 4.0]}
  - {name: LHipSag, type: revolute, parent: Waist, child: LHipMot, xyz: [0.0, 0.023, 0.0], axis: [0.0, 1.0, 0.0], limit: [-1.9199, 0.7854, 50.0, 4.0]}
  - {name: LHipLat, type: revolute, parent: LHipMot, child: LThighUpLeg, xyz: [0.0, 0.0496, 0.0], axis: [1.0, 0.0, 0.0], limit: [-0.4363, 1.0472, 50.0, 4.0]}
  - {name: LHipYaw, type: revolute, parent: LThighUpLeg, child: LThighLowLeg, xyz: [0.0, 0.0, -0.1024], axis: [0.0, 0.0, 1.0], limit: [-0.8727, 0.8727, 50.0, 4.0]}
  - {name: LKneeSag, type: revolute, parent: LThighLowLeg, child: LLowLeg, xyz: [0.0, 0.0, -0.1234], axis: [0.0, 1.0, 0.0], limit: [-0.1745, 1.9199, 50.0, 4.0]}
  - {name: LAnkLat, type: revolute, parent: LLowLeg, child: LFootmot, xyz: [0.0, 0.0, -0.201], axis: [1.0, 0.0, 0.0], limit: [-0.6109, 0.6109, 50.0, 4.0]}
  - {name: LAnkSag, type: revolute, parent: LFootmot, child: LFoot, xyz: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], limit: [-1.2217, 1.2217, 50.0, 4.0]}
  - {name: l_ankle_joint, type: fixed, parent: LFoot, child: l_ankle, xyz: [0.0, 0.0, 0.0]}
  - {name: r_ankle_joint, type: fixed, parent: RFoot, child: r_ankle, xyz: [0.0, 0.0, 0.0]}
  - {name: l_sole_joint, type: fixed, parent: LFoot, child: l_sole, xyz: [0.0, 0.0, -0.09]}
  - {name: r_sole_joint, type: fixed, parent: RFoot, child: r_sole, xyz: [0.0, 0.0, -0.09]}
  - {name: l_toe_joint, type: fixed, parent: l_sole, child: l_toe, xyz: [0.13, 0.0, 0.0]}
  - {name: r_toe_joint, type: fixed, parent: r_sole, child: r_toe, xyz: [0.13, 0.0, 0.0]}
  - {name: l_foot_upper_right_joint, type: fixed, parent: l_sole, child: l_foot_upper_right_link, xyz: [0.13, -0.05, 0.0]}
  - {name: l_foot_upper_left_joint, type: fixed, parent: l_sole, child: l_foot_upper_left_link, xyz: [0.13, 0.05, 0.0]}
  - {name: l_foot_lower_right_joint, type: fixed, parent: l_sole, child: l_foot_lower_right_link, xyz: [-0.07, -0.05, 0.0]}
  - {name: l_foot_lower_left_joint, type: fixed, parent: l_sole, child: l_foot_lower_left_link, xyz: [-0.07, 0.05, 0.0]}
  - {name: r_foot_upper_right_joint, type: fixed, parent: r_sole, child: r_foot_upper_right_link, xyz: [0.13, -0.05, 0.0]}
  - {name: r_foot_upper_left_joint, type: fixed, parent: r_sole, child: r_foot_upper_left_link, xyz: [0.13, 0.05, 0.0]}
  - {name: r_foot_lower_right_joint, type: fixed, parent: r_sole, child: r_foot_lower_right_link, xyz: [-0.07, -0.05, 0.0]}
  - {name: r_foot_lower_left_joint, type: fixed, parent: r_sole, child: r_foot_lower_left_link, xyz: [-0.07, 0.05, 0.0]}
  - {name: RShSag, type: revolute, parent: DWYTorso, child: RShp, xyz: [-0.014976503999999998, -0.0825, 0.15770847], axis: [0.0, 1.0, 0.0], limit: [-3.4034, 1.6581, 50.0, 4.0]}
  - {name: RShLat, type: revolute, parent: RShp, child: RShr, xyz: [0.0, -0.07329999999999999, 0.0], axis: [1.0, 0.0, 0.0], limit: [-2.094, 0.31415, 50.0, 4.0]}
  - {name: RShYaw, type: revolute, parent: RShr, child: RShy, xyz: [0.0, 0.0, -0.04480846999999999], axis: [0.0, 0.0, 1.0], limit: [-1.5708, 1.5708, 50.0, 4.0]}
  - {name: RElbj, type: revolute, parent: RShy, child: RElb, xyz: [0.015, 0.0, -0.13519152999999998], axis: [0.0, 1.0, 0.0], limit: [-2.3562, 0.0, 50.0, 4.0]}
  - {name: LShSag, type: revolute, parent: DWYTorso, child: LShp, xyz: [-0.014976503999999998, 0.0825, 0.15770847], axis: [0.0, 1.0, 0.0], limit: [-3.4034, 1.6581, 50.0, 4.0]}
  - {name: LShLat, type: revolute, parent: LShp, child: LShr, xyz: [0.0, 0.07329999999999999, 0.0], axis: [1.0, 0.0, 0.0], limit: [-0.31415, 2.094, 50.0, 4.0]}
  - {name: LShYaw, type: revolute, parent: LShr, child: LShy, xyz: [0.0, 0.0, -0.04480846999999999], axis: [0.0, 0.0, 1.0], limit: [-1.5708, 1.5708, 50.0, 4.0]}
  - {name: LElbj, type: revolute, parent: LShy, child: LElb, xyz: [0.015, 0.0, -0.13519152999999998], axis: [0.0, 1.0, 0.0], limit: [-2.3562, 0.0, 50.0, 4.0]}
  - {name: LForearmPlate, type: revolute, parent: LElb, child: LForearm, xyz: [-0.015, 0.0, -0.1078], axis: [0.0, 0.0, 1.0], limit: [-1.5708, 1.5708, 5.0, 4.0]}
  - {name: LWrj1, type: revolute, parent: LForearm, child: LWrMot2, xyz: [0.0, 0.0, -0.08688], axis: [0.0, 1.0, 0.0], limit: [-0.524, 0.524, 5.0, 4.0]}
  - {name: LWrj2, type: revolute, parent: LWrMot2, child: LWrMot3, xyz: [0.0, 0.0, 0.0], axis: [1.0, 0.0, 0.0], limit: [-0.785375, 1.395, 5.0, 4.0]}
  - {name: l_wrist_joint, type: fixed, parent: LWrMot3, child: l_wrist, xyz: [0.0, 0.0, 0.0]}
  - {name: RForearmPlate, type: revolute, parent: RElb, child: RForearm, xyz: [-0.015, 0.0, -0.1078], axis: [0.0, 0.0, 1.0], limit: [-1.5708, 1.5708, 5.0, 4.0]}
  - {name: RWrj1, type: revolute, parent: RForearm, child: RWrMot2, xyz: [0.0, 0.0, -0.08688], axis: [0.0, 1.0, 0.0], limit: [-0.524, 0.524, 5.0, 4.0]}
  - {name: RWrj2, type: revolute, parent: RWrMot2, child: RWrMot3, xyz: [0.0, 0.0, 0.0], axis: [1.0, 0.0, 0.0], limit: [-1.395, 0.785375, 5.0, 4.0]}
  - {name: r_wrist_joint, type: fixed, parent: RWrMot3, child: r_wrist, xyz: [0.0, 0.0, 0.0]}
  - {name: l_arm_ft_joint, type: fixed, parent: LForearm, child: l_arm_ft, xyz: [0.0, 0.0, 0.0]}
  - {name: r_arm_ft_joint, type: fixed, parent: RForearm, child: r_arm_ft, xyz: [0.0, 0.0, 0.0]}
  - {name: l_leg_ft_joint, type: fixed, parent: LFoot, child: l_leg_ft, xyz: [0.0, 0.0, -0.065]}
  - {name: r_leg_ft_joint, type: fixed, parent: RFoot, child: r_leg_ft, xyz: [0.0, 0.0, -0.065]}
  - {name: r_handj, type: fixed, parent: RWrMot3, child: RSoftHand, xyz: [0.0, 0.0, -0.07]}
  - {name: l_handj, type: fixed, parent: LWrMot3, child: LSoftHand, xyz: [0.0, 0.0, -0.07]}
  - {name: l_hand_upper_right_joint, type: fixed, parent: LSoftHand, child: l_hand_upper_right_link, xyz: [0.04, 0.0, -0.03]}
  - {name: l_hand_upper_left_joint, type: fixed, parent: LSoftHand, child: l_hand_upper_left_link, xyz: [0.04, 0.0, 0.03]}
  - {name: l_hand_lower_right_joint, type: fixed, parent: LSoftHand, child: l_hand_lower_right_link, xyz: [-0.04, 0.0, -0.03]}
  - {name: l_hand_lower_left_joint, type: fixed, parent: LSoftHand, child: l_hand_lower_left_link, xyz: [-0.04, 0.0, 0.03]}
  - {name: r_hand_upper_right_joint, type: fixed, parent: RSoftHand, child: r_hand_upper_right_link, xyz: [0.04, 0.0, -0.03]}
  - {name: r_hand_upper_left_joint, type: fixed, parent: RSoftHand, child: r_hand_upper_left_link, xyz: [0.04, 0.0, 0.03]}
  - {name: r_hand_lower_right_joint, type: fixed, parent: RSoftHand, child: r_hand_lower_right_link, xyz: [-0.04, 0.0, -0.03]}
  - {name: r_hand_lower_left_joint, type: fixed, parent: RSoftHand, child: r_hand_lower_left_link, xyz: [-0.04, 0.0, 0.03]}
  - {name: imu_joint, type: fixed, parent: Waist, child: imu_link, xyz: [-0.072, -0.0068, 0.044], rpy: [1.57079632679, 0.0, 1.57079632679]}

# Project frames: fixed to a parent link. Contact frames have their z-axis along the inward
# normal (the surface normal when the contact is flat on a surface).
frames:
  # palms: the palm surface 0.03 m on the palm side of the hand's mid-plane (the upstream
  # *_hand_* corner frames lie on that mid-plane, through the forearm axis)
  - {name: l_palm, parent: LSoftHand, xyz: [0.0, -0.03, 0.0], rpy: [-1.5707963267948966, 0.0, 0.0]}
  - {name: r_palm, parent: RSoftHand, xyz: [0.0, 0.03, 0.0], rpy: [1.5707963267948966, 0.0, 0.0]}
  - {name: l_palm_upper_left, parent: LSoftHand, xyz: [0.04, -0.03, 0.03]}
  - {name: l_palm_upper_right, parent: LSoftHand, xyz: [0.04, -0.03, -0.03]}
  - {name: l_palm_lower_right, parent: LSoftHand, xyz: [-0.04, -0.03, -0.03]}
  - {name: l_palm_lower_left, parent: LSoftHand, xyz: [-0.04, -0.03, 0.03]}
  - {name: r_palm_upper_left, parent: RSoftHand, xyz: [0.04, 0.03, 0.03]}
  - {name: r_palm_upper_right, parent: RSoftHand, xyz: [0.04, 0.03, -0.03]}
  - {name: r_palm_lower_right, parent: RSoftHand, xyz: [-0.04, 0.03, -0.03]}
  - {name: r_palm_lower_left, parent: RSoftHand, xyz: [-0.04, 0.03, 0.03]}
  - {name: l_knee, parent: LLowLeg, xyz: [0.045, 0.0, -0.03], rpy: [0.0, -1.5707963267948966, 0.0]}
  - {name: r_knee, parent: RLowLeg, xyz: [0.045, 0.0, -0.03], rpy: [0.0, -1.5707963267948966, 0.0]}
  - {name: l_elbow, parent: LElb, xyz: [-0.04, 0.0, -0.02], rpy: [0.0, 1.5707963267948966, 0.0]}
  - {name: r_elbow, parent: RElb, xyz: [-0.04, 0.0, -0.02], rpy: [0.0, 1.5707963267948966, 0.0]}
  - {name: l_hip, parent: Waist, xyz: [0.0, 0.0726, 0.0]}
  - {name: r_hip, parent: Waist, xyz: [0.0, -0.0726, 0.0]}
  - {name: l_shoulder, parent: DWYTorso, xyz: [-0.014976504, 0.0825, 0.15770847]}
  - {name: r_shoulder, parent: DWYTorso, xyz: [-0.014976504, -0.0825, 0.15770847]}

# Collision primitives per link, in the link frame: spheres {sphere: radius, xyz} and boxes
# {box: [sx, sy, sz], xyz}. The sole boxes span the upstream sole corners (0.20 x 0.10 m);
# the palm boxes span the palm corners (0.08 x 0.06 m) between the palm plane and the hand's
# mid-plane y = 0.
collision:
  Waist:
    - {sphere: 0.065, xyz: [-0.02, 0.04, 0.03]}
    - {sphere: 0.065, xyz: [-0.02, -0.04, 0.03]}
  DWYTorso:
    - {sphere: 0.07, xyz: [-0.035, 0.045, 0.07]}
    - {sphere: 0.07, xyz: [-0.035, -0.045, 0.07]}
    - {sphere: 0.07, xyz: [-0.035, 0.045, 0.16]}
    - {sphere: 0.07, xyz: [-0.035, -0.045, 0.16]}
    - {sphere: 0.06, xyz: [-0.03, 0.0, 0.26]}
  LThighUpLeg: [{sphere: 0.05, xyz: [0.0, 0.0, -0.05]}]
  RThighUpLeg: [{sphere: 0.05, xyz: [0.0, 0.0, -0.05]}]
  LThighLowLeg: [{sphere: 0.05, xyz: [0.0, 0.0, -0.02]}, {sphere: 0.05, xyz: [0.0, 0.0, -0.08]}]
  RThighLowLeg: [{sphere: 0.05, xyz: [0.0, 0.0, -0.02]}, {sphere: 0.05, xyz: [0.0, 0.0, -0.08]}]
  LLowLeg: [{sphere: 0.045, xyz: [0.0, 0.0, -0.03]}, {sphere: 0.04, xyz: [0.0, 0.0, -0.09]}, {sphere: 0.04, xyz: [0.0, 0.0, -0.15]}]
  RLowLeg: [{sphere: 0.045, xyz: [0.0, 0.0, -0.03]}, {sphere: 0.04, xyz: [0.0, 0.0, -0.09]}, {sphere: 0.04, xyz: [0.0, 0.0, -0.15]}]
  LFoot: [{box: [0.2, 0.1, 0.04], xyz: [0.03, 0.0, -0.07]}]
  RFoot: [{box: [0.2, 0.1, 0.04], xyz: [0.03, 0.0, -0.07]}]
  LShr: [{sphere: 0.045, xyz: [0.0, 0.0, 0.0]}]
  RShr: [{sphere: 0.045, xyz: [0.0, 0.0, 0.0]}]
  LShy: [{sphere: 0.04, xyz: [0.0, 0.0, -0.03]}, {sphere: 0.04, xyz: [0.01, 0.0, -0.09]}]
  RShy: [{sphere: 0.04, xyz: [0.0, 0.0, -0.03]}, {sphere: 0.04, xyz: [0.01, 0.0, -0.09]}]
  LElb: [{sphere: 0.035, xyz: [-0.005, 0.0, -0.01]}, {sphere: 0.035, xyz: [-0.005, 0.0, -0.07]}]
  RElb: [{sphere: 0.035, xyz: [-0.005, 0.0, -0.01]}, {sphere: 0.035, xyz: [-0.005, 0.0, -0.07]}]
  LForearm: [{sphere: 0.022, xyz: [0.0, 0.0, -0.04]}]
  RForearm: [{sphere: 0.022, xyz: [0.0, 0.0, -0.04]}]
  LSoftHand: [{box: [0.08, 0.03, 0.06], xyz: [0.0, -0.015, 0.0]}]
  RSoftHand: [{box: [0.08, 0.03, 0.06], xyz: [0.0, 0.015, 0.0]}]
