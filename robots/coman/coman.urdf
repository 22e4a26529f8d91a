<?xml version='1.0' encoding='utf-8'?>
<!-- Generated from model.yaml by `climb urdf`; do not edit by hand. -->
<robot name="coman">
  <link name="Waist">
    <inertial>
      <origin xyz="-0.026391145 -0.00058216364 0.052632312" rpy="0.0 0.0 0.0"/>
      <mass value="1.8008695"/>
      <inertia ixx="0.0051032982" ixy="-5.7170981e-05" ixz="0.0016920543" iyy="0.006241636" iyz="1.7225949e-05" izz="0.0024517762"/>
    </inertial>
    <visual name="Waist_visual_0">
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <origin xyz="-0.02 0.04 0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="Waist_visual_1">
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <origin xyz="-0.02 -0.04 0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="Waist_collision_0">
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <origin xyz="-0.02 0.04 0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="Waist_collision_1">
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <origin xyz="-0.02 -0.04 0.03" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="gaze">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="DWL">
    <inertial>
      <origin xyz="0.00042999707 -0.0097650317 0.033011157" rpy="0.0 0.0 0.0"/>
      <mass value="0.54588774"/>
      <inertia ixx="0.00097126578" ixy="-7.2101244e-07" ixz="1.1440119e-06" iyy="0.00074686706" iyz="-0.00017450917" izz="0.00062196235"/>
    </inertial>
  </link>
  <link name="DWS">
    <inertial>
      <origin xyz="-0.0021273416 0.0033575235 -0.0010076896" rpy="0.0 0.0 0.0"/>
      <mass value="0.75398402"/>
      <inertia ixx="0.00034093348" ixy="-6.2120042e-06" ixz="-1.3863473e-06" iyy="0.00039581916" iyz="1.443019e-06" izz="0.00037449753"/>
    </inertial>
  </link>
  <link name="DWYTorso">
    <inertial>
      <origin xyz="-0.0358501 1.8286043e-05 0.117557148" rpy="0.0 0.0 0.0"/>
      <mass value="6.3617175"/>
      <inertia ixx="0.034089342" ixy="-9.8308572e-06" ixz="-0.0007564929" iyy="0.030117357" iyz="6.2443771e-06" izz="0.025296582"/>
    </inertial>
    <visual name="DWYTorso_visual_0">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 0.045 0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="DWYTorso_visual_1">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 -0.045 0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="DWYTorso_visual_2">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 0.045 0.16" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="DWYTorso_visual_3">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 -0.045 0.16" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="DWYTorso_visual_4">
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <origin xyz="-0.03 0.0 0.26" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="DWYTorso_collision_0">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 0.045 0.07" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="DWYTorso_collision_1">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 -0.045 0.07" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="DWYTorso_collision_2">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 0.045 0.16" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="DWYTorso_collision_3">
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <origin xyz="-0.035 -0.045 0.16" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="DWYTorso_collision_4">
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <origin xyz="-0.03 0.0 0.26" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RHipMot">
    <inertial>
      <origin xyz="-0.0003269678 -0.023587321 -0.00026496509" rpy="0.0 0.0 0.0"/>
      <mass value="0.89258227"/>
      <inertia ixx="0.00047672294" ixy="-3.9936567e-06" ixz="-2.4802574e-06" iyy="0.0005458038" iyz="-3.3389575e-06" izz="0.0005126859"/>
    </inertial>
  </link>
  <link name="RThighUpLeg">
    <inertial>
      <origin xyz="0.0012591632 -0.016896372 -0.058903336" rpy="0.0 0.0 0.0"/>
      <mass value="1.0246101"/>
      <inertia ixx="0.0009165719" ixy="-1.4449904e-06" ixz="-1.6685011e-05" iyy="0.00104849584" iyz="2.5492874e-05" izz="0.00068637197"/>
    </inertial>
    <visual name="RThighUpLeg_visual_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.05" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RThighUpLeg_collision_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.05" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RThighLowLeg">
    <inertial>
      <origin xyz="0.00098720058 0.00067037262 -0.075716843" rpy="0.0 0.0 0.0"/>
      <mass value="1.7001134"/>
      <inertia ixx="0.0038979546" ixy="1.7802399e-06" ixz="2.6403262e-05" iyy="0.0039360845" iyz="4.522711e-05" izz="0.00090218711"/>
    </inertial>
    <visual name="RThighLowLeg_visual_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.02" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="RThighLowLeg_visual_1">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RThighLowLeg_collision_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.02" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="RThighLowLeg_collision_1">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RLowLeg">
    <inertial>
      <origin xyz="0.0024612666 -0.0053099614 -0.08598948" rpy="0.0 0.0 0.0"/>
      <mass value="1.4098179"/>
      <inertia ixx="0.0040604004" ixy="1.1227206e-05" ixz="1.2260973e-05" iyy="0.004005652855" iyz="0.00051899176" izz="0.0012414054"/>
    </inertial>
    <visual name="RLowLeg_visual_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="RLowLeg_visual_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="RLowLeg_visual_2">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.15" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RLowLeg_collision_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="RLowLeg_collision_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="RLowLeg_collision_2">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.15" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RFootmot">
    <inertial>
      <origin xyz="0.00088067281 -0.00092224881 0.00023038476" rpy="0.0 0.0 0.0"/>
      <mass value="0.72992131"/>
      <inertia ixx="0.00032034425" ixy="7.6346303e-06" ixz="2.5430158e-07" iyy="0.00036584358" iyz="-3.6889276e-06" izz="0.00036065156"/>
    </inertial>
  </link>
  <link name="RFoot">
    <inertial>
      <origin xyz="0.00969210464 -0.0090460227 -0.043062308" rpy="0.0 0.0 0.0"/>
      <mass value="0.66646684"/>
      <inertia ixx="0.0012944808" ixy="-9.2387693e-05" ixz="0.00020080105" iyy="0.0015851846" iyz="0.00027599327" izz="0.0013326766"/>
    </inertial>
    <visual name="RFoot_visual_0">
      <geometry>
        <box size="0.2 0.1 0.04"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RFoot_collision_0">
      <geometry>
        <box size="0.2 0.1 0.04"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LHipMot">
    <inertial>
      <origin xyz="-0.0003269678 0.023587321 -0.00026496509" rpy="0.0 0.0 0.0"/>
      <mass value="0.89258227"/>
      <inertia ixx="0.00047672294" ixy="3.9936567e-06" ixz="-2.4802574e-06" iyy="0.0005458038" iyz="3.3389575e-06" izz="0.0005126859"/>
    </inertial>
  </link>
  <link name="LThighUpLeg">
    <inertial>
      <origin xyz="0.0012591632 0.016896372 -0.058903336" rpy="0.0 0.0 0.0"/>
      <mass value="1.0246101"/>
      <inertia ixx="0.0009165719" ixy="1.4449904e-06" ixz="-1.6685011e-05" iyy="0.00104849584" iyz="-2.5492874e-05" izz="0.00068637197"/>
    </inertial>
    <visual name="LThighUpLeg_visual_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.05" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LThighUpLeg_collision_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.05" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LThighLowLeg">
    <inertial>
      <origin xyz="0.00098720058 -0.00067037262 -0.075716843" rpy="0.0 0.0 0.0"/>
      <mass value="1.7001134"/>
      <inertia ixx="0.0038979546" ixy="-1.7802399e-06" ixz="2.6403262e-05" iyy="0.0039360845" iyz="-4.522711e-05" izz="0.00090218711"/>
    </inertial>
    <visual name="LThighLowLeg_visual_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.02" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="LThighLowLeg_visual_1">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LThighLowLeg_collision_0">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.02" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="LThighLowLeg_collision_1">
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LLowLeg">
    <inertial>
      <origin xyz="0.0024612666 0.0053099614 -0.085989484" rpy="0.0 0.0 0.0"/>
      <mass value="1.4098179"/>
      <inertia ixx="0.0040604004" ixy="-1.1227206e-05" ixz="1.2260973e-05" iyy="0.004005652855" iyz="-0.00051899176" izz="0.0012414054"/>
    </inertial>
    <visual name="LLowLeg_visual_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="LLowLeg_visual_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="LLowLeg_visual_2">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.15" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LLowLeg_collision_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="LLowLeg_collision_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="LLowLeg_collision_2">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.15" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LFootmot">
    <inertial>
      <origin xyz="0.00088067281 0.00092224881 0.00023038476" rpy="0.0 0.0 0.0"/>
      <mass value="0.72992131"/>
      <inertia ixx="0.00032034425" ixy="-7.6346303e-06" ixz="2.5430158e-07" iyy="0.00036584358" iyz="3.6889276e-06" izz="0.00036065156"/>
    </inertial>
  </link>
  <link name="LFoot">
    <inertial>
      <origin xyz="0.0096921046 0.0090460227 -0.043062308" rpy="0.0 0.0 0.0"/>
      <mass value="0.66646684"/>
      <inertia ixx="0.0012944808" ixy="9.2387693e-05" ixz="0.00020080105" iyy="0.0015851846" iyz="-0.00027599327" izz="0.0013326766"/>
    </inertial>
    <visual name="LFoot_visual_0">
      <geometry>
        <box size="0.2 0.1 0.04"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LFoot_collision_0">
      <geometry>
        <box size="0.2 0.1 0.04"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="l_ankle">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_ankle">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_sole">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_sole">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_toe">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_toe">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_foot_upper_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_foot_upper_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_foot_lower_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_foot_lower_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_foot_upper_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_foot_upper_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_foot_lower_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_foot_lower_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="RShp">
    <inertial>
      <origin xyz="0.0099500565 -0.038682024 0.00016446924" rpy="0.0 0.0 0.0"/>
      <mass value="0.56782202"/>
      <inertia ixx="0.00078337456" ixy="0.00019035768" ixz="-3.0037676e-06" iyy="0.00063399921" iyz="4.3840774e-06" izz="0.001008054"/>
    </inertial>
  </link>
  <link name="RShr">
    <inertial>
      <origin xyz="-0.0038936743 2.2022151e-06 -0.0048616005" rpy="0.0 0.0 0.0"/>
      <mass value="0.77683752"/>
      <inertia ixx="0.00045812904" ixy="-2.4111086e-07" ixz="9.2521185e-06" iyy="0.00043089204" iyz="-4.721695e-07" izz="0.00034174855"/>
    </inertial>
    <visual name="RShr_visual_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RShr_collision_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RShy">
    <inertial>
      <origin xyz="0.0022714213 -0.0071091517 -0.057455221" rpy="0.0 0.0 0.0"/>
      <mass value="1.0462304"/>
      <inertia ixx="0.0030934574" ixy="6.6702837e-05" ixz="0.00030222291" iyy="0.0029181573" iyz="-0.00052663661" izz="0.00080830389"/>
    </inertial>
    <visual name="RShy_visual_0">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="RShy_visual_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.01 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RShy_collision_0">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="RShy_collision_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.01 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RElb">
    <inertial>
      <origin xyz="-0.00065553403 -0.00093464748 -0.00093101289" rpy="0.0 0.0 0.0"/>
      <mass value="0.63306933"/>
      <inertia ixx="0.00022599075" ixy="-2.637647e-07" ixz="-9.8007285e-06" iyy="0.00027781302" iyz="-2.0435288e-06" izz="0.00021878992"/>
    </inertial>
    <visual name="RElb_visual_0">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.01" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="RElb_visual_1">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RElb_collision_0">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.01" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="RElb_collision_1">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LShp">
    <inertial>
      <origin xyz="0.0099500565 0.038682024 0.00016446924" rpy="0.0 0.0 0.0"/>
      <mass value="0.56782202"/>
      <inertia ixx="0.00078337456" ixy="-0.00019035768" ixz="-3.0037676e-06" iyy="0.00063399921" iyz="-4.3840774e-06" izz="0.001008054"/>
    </inertial>
  </link>
  <link name="LShr">
    <inertial>
      <origin xyz="-0.0038936743 -2.2022151e-06 -0.0048616005" rpy="0.0 0.0 0.0"/>
      <mass value="0.77683752"/>
      <inertia ixx="0.00045812904" ixy="2.4111086e-07" ixz="9.2521185e-06" iyy="0.00043089204" iyz="4.721695e-07" izz="0.00034174855"/>
    </inertial>
    <visual name="LShr_visual_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LShr_collision_0">
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LShy">
    <inertial>
      <origin xyz="0.0022714213 0.0071091517 -0.057455221" rpy="0.0 0.0 0.0"/>
      <mass value="1.0462304"/>
      <inertia ixx="0.0030934574" ixy="-6.6702837e-05" ixz="0.00030222291" iyy="0.0029181573" iyz="0.00052663661" izz="0.00080830389"/>
    </inertial>
    <visual name="LShy_visual_0">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="LShy_visual_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.01 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LShy_collision_0">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="LShy_collision_1">
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <origin xyz="0.01 0.0 -0.09" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LElb">
    <inertial>
      <origin xyz="-0.00065553403 0.00093464748 -0.00093101289" rpy="0.0 0.0 0.0"/>
      <mass value="0.63306933"/>
      <inertia ixx="0.00022599075" ixy="2.637647e-07" ixz="-9.8007285e-06" iyy="0.00027781302" iyz="2.0435288e-06" izz="0.00021878992"/>
    </inertial>
    <visual name="LElb_visual_0">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.01" rpy="0.0 0.0 0.0"/>
    </visual>
    <visual name="LElb_visual_1">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LElb_collision_0">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.01" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision name="LElb_collision_1">
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <origin xyz="-0.005 0.0 -0.07" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LForearm">
    <inertial>
      <origin xyz="0.0 0.0 -0.028200000000000003" rpy="0.0 0.0 0.0"/>
      <mass value="0.93351655"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual name="LForearm_visual_0">
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.04" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LForearm_collision_0">
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.04" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LWrMot2">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.26070556"/>
      <inertia ixx="0.000132" ixy="0.0" ixz="0.0" iyy="0.000132" iyz="0.0" izz="5.213e-05"/>
    </inertial>
  </link>
  <link name="LWrMot3">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.054007518"/>
      <inertia ixx="2.16e-05" ixy="0.0" ixz="0.0" iyy="2.16e-05" iyz="0.0" izz="2.16e-05"/>
    </inertial>
  </link>
  <link name="l_wrist">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="RForearm">
    <inertial>
      <origin xyz="0.0 0.0 -0.028200000000000003" rpy="0.0 0.0 0.0"/>
      <mass value="0.93351655"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual name="RForearm_visual_0">
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.04" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RForearm_collision_0">
      <geometry>
        <sphere radius="0.022"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.04" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="RWrMot2">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.26070556"/>
      <inertia ixx="0.000132" ixy="0.0" ixz="0.0" iyy="0.000132" iyz="0.0" izz="5.213e-05"/>
    </inertial>
  </link>
  <link name="RWrMot3">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.054007518"/>
      <inertia ixx="2.16e-05" ixy="0.0" ixz="0.0" iyy="2.16e-05" iyz="0.0" izz="2.16e-05"/>
    </inertial>
  </link>
  <link name="r_wrist">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_arm_ft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_arm_ft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_leg_ft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_leg_ft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="RSoftHand">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual name="RSoftHand_visual_0">
      <geometry>
        <box size="0.08 0.03 0.06"/>
      </geometry>
      <origin xyz="0.0 0.015 0.0" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="RSoftHand_collision_0">
      <geometry>
        <box size="0.08 0.03 0.06"/>
      </geometry>
      <origin xyz="0.0 0.015 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="LSoftHand">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual name="LSoftHand_visual_0">
      <geometry>
        <box size="0.08 0.03 0.06"/>
      </geometry>
      <origin xyz="0.0 -0.015 0.0" rpy="0.0 0.0 0.0"/>
    </visual>
    <collision name="LSoftHand_collision_0">
      <geometry>
        <box size="0.08 0.03 0.06"/>
      </geometry>
      <origin xyz="0.0 -0.015 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="l_hand_upper_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_hand_upper_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_hand_lower_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_hand_lower_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_hand_upper_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_hand_upper_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_hand_lower_right_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_hand_lower_left_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="imu_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="l_palm">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_palm">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_palm_upper_left">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_palm_upper_right">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_palm_lower_right">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_palm_lower_left">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_palm_upper_left">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_palm_upper_right">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_palm_lower_right">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_palm_lower_left">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_knee">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_knee">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_elbow">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_elbow">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_hip">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_hip">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <joint name="gaze_joint" type="fixed">
    <parent link="torso"/>
    <child link="gaze"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="base_joint" type="fixed">
    <parent link="Waist"/>
    <child link="base_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="torso_joint" type="fixed">
    <parent link="DWYTorso"/>
    <child link="torso"/>
    <origin xyz="-0.014976503999999998 0.0 0.15770847" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="WaistLat" type="revolute">
    <parent link="Waist"/>
    <child link="DWL"/>
    <origin xyz="0.020281504 0.0 0.11912053" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.93969262078 0.0 0.34202014332"/>
    <limit effort="50.0" velocity="4.0" lower="-0.5236" upper="0.5235"/>
  </joint>
  <joint name="WaistSag" type="revolute">
    <parent link="DWL"/>
    <child link="DWS"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.3491" upper="0.8727"/>
  </joint>
  <joint name="WaistYaw" type="revolute">
    <parent link="DWS"/>
    <child link="DWYTorso"/>
    <origin xyz="0.0 0.0 0.04749999" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.3963" upper="1.3962"/>
  </joint>
  <joint name="RHipSag" type="revolute">
    <parent link="Waist"/>
    <child link="RHipMot"/>
    <origin xyz="0.0 -0.023 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.9199" upper="0.7854"/>
  </joint>
  <joint name="RHipLat" type="revolute">
    <parent link="RHipMot"/>
    <child link="RThighUpLeg"/>
    <origin xyz="0.0 -0.0496 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.0472" upper="0.4363"/>
  </joint>
  <joint name="RHipYaw" type="revolute">
    <parent link="RThighUpLeg"/>
    <child link="RThighLowLeg"/>
    <origin xyz="0.0 0.0 -0.1024" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.8727" upper="0.8727"/>
  </joint>
  <joint name="RKneeSag" type="revolute">
    <parent link="RThighLowLeg"/>
    <child link="RLowLeg"/>
    <origin xyz="0.0 0.0 -0.1234" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.1745" upper="1.9199"/>
  </joint>
  <joint name="RAnkLat" type="revolute">
    <parent link="RLowLeg"/>
    <child link="RFootmot"/>
    <origin xyz="0.0 0.0 -0.201" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.6109" upper="0.6109"/>
  </joint>
  <joint name="RAnkSag" type="revolute">
    <parent link="RFootmot"/>
    <child link="RFoot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.2217" upper="1.2217"/>
  </joint>
  <joint name="LHipSag" type="revolute">
    <parent link="Waist"/>
    <child link="LHipMot"/>
    <origin xyz="0.0 0.023 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.9199" upper="0.7854"/>
  </joint>
  <joint name="LHipLat" type="revolute">
    <parent link="LHipMot"/>
    <child link="LThighUpLeg"/>
    <origin xyz="0.0 0.0496 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.4363" upper="1.0472"/>
  </joint>
  <joint name="LHipYaw" type="revolute">
    <parent link="LThighUpLeg"/>
    <child link="LThighLowLeg"/>
    <origin xyz="0.0 0.0 -0.1024" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.8727" upper="0.8727"/>
  </joint>
  <joint name="LKneeSag" type="revolute">
    <parent link="LThighLowLeg"/>
    <child link="LLowLeg"/>
    <origin xyz="0.0 0.0 -0.1234" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.1745" upper="1.9199"/>
  </joint>
  <joint name="LAnkLat" type="revolute">
    <parent link="LLowLeg"/>
    <child link="LFootmot"/>
    <origin xyz="0.0 0.0 -0.201" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.6109" upper="0.6109"/>
  </joint>
  <joint name="LAnkSag" type="revolute">
    <parent link="LFootmot"/>
    <child link="LFoot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.2217" upper="1.2217"/>
  </joint>
  <joint name="l_ankle_joint" type="fixed">
    <parent link="LFoot"/>
    <child link="l_ankle"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_ankle_joint" type="fixed">
    <parent link="RFoot"/>
    <child link="r_ankle"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_sole_joint" type="fixed">
    <parent link="LFoot"/>
    <child link="l_sole"/>
    <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_sole_joint" type="fixed">
    <parent link="RFoot"/>
    <child link="r_sole"/>
    <origin xyz="0.0 0.0 -0.09" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_toe_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_toe"/>
    <origin xyz="0.13 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_toe_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_toe"/>
    <origin xyz="0.13 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_foot_upper_right_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_foot_upper_right_link"/>
    <origin xyz="0.13 -0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_foot_upper_left_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_foot_upper_left_link"/>
    <origin xyz="0.13 0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_foot_lower_right_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_foot_lower_right_link"/>
    <origin xyz="-0.07 -0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_foot_lower_left_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_foot_lower_left_link"/>
    <origin xyz="-0.07 0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_foot_upper_right_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_foot_upper_right_link"/>
    <origin xyz="0.13 -0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_foot_upper_left_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_foot_upper_left_link"/>
    <origin xyz="0.13 0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_foot_lower_right_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_foot_lower_right_link"/>
    <origin xyz="-0.07 -0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_foot_lower_left_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_foot_lower_left_link"/>
    <origin xyz="-0.07 0.05 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="RShSag" type="revolute">
    <parent link="DWYTorso"/>
    <child link="RShp"/>
    <origin xyz="-0.014976503999999998 -0.0825 0.15770847" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-3.4034" upper="1.6581"/>
  </joint>
  <joint name="RShLat" type="revolute">
    <parent link="RShp"/>
    <child link="RShr"/>
    <origin xyz="0.0 -0.07329999999999999 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-2.094" upper="0.31415"/>
  </joint>
  <joint name="RShYaw" type="revolute">
    <parent link="RShr"/>
    <child link="RShy"/>
    <origin xyz="0.0 0.0 -0.04480846999999999" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.5708" upper="1.5708"/>
  </joint>
  <joint name="RElbj" type="revolute">
    <parent link="RShy"/>
    <child link="RElb"/>
    <origin xyz="0.015 0.0 -0.13519152999999998" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-2.3562" upper="0.0"/>
  </joint>
  <joint name="LShSag" type="revolute">
    <parent link="DWYTorso"/>
    <child link="LShp"/>
    <origin xyz="-0.014976503999999998 0.0825 0.15770847" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-3.4034" upper="1.6581"/>
  </joint>
  <joint name="LShLat" type="revolute">
    <parent link="LShp"/>
    <child link="LShr"/>
    <origin xyz="0.0 0.07329999999999999 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-0.31415" upper="2.094"/>
  </joint>
  <joint name="LShYaw" type="revolute">
    <parent link="LShr"/>
    <child link="LShy"/>
    <origin xyz="0.0 0.0 -0.04480846999999999" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="4.0" lower="-1.5708" upper="1.5708"/>
  </joint>
  <joint name="LElbj" type="revolute">
    <parent link="LShy"/>
    <child link="LElb"/>
    <origin xyz="0.015 0.0 -0.13519152999999998" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="50.0" velocity="4.0" lower="-2.3562" upper="0.0"/>
  </joint>
  <joint name="LForearmPlate" type="revolute">
    <parent link="LElb"/>
    <child link="LForearm"/>
    <origin xyz="-0.015 0.0 -0.1078" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="5.0" velocity="4.0" lower="-1.5708" upper="1.5708"/>
  </joint>
  <joint name="LWrj1" type="revolute">
    <parent link="LForearm"/>
    <child link="LWrMot2"/>
    <origin xyz="0.0 0.0 -0.08688" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="5.0" velocity="4.0" lower="-0.524" upper="0.524"/>
  </joint>
  <joint name="LWrj2" type="revolute">
    <parent link="LWrMot2"/>
    <child link="LWrMot3"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="5.0" velocity="4.0" lower="-0.785375" upper="1.395"/>
  </joint>
  <joint name="l_wrist_joint" type="fixed">
    <parent link="LWrMot3"/>
    <child link="l_wrist"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="RForearmPlate" type="revolute">
    <parent link="RElb"/>
    <child link="RForearm"/>
    <origin xyz="-0.015 0.0 -0.1078" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="5.0" velocity="4.0" lower="-1.5708" upper="1.5708"/>
  </joint>
  <joint name="RWrj1" type="revolute">
    <parent link="RForearm"/>
    <child link="RWrMot2"/>
    <origin xyz="0.0 0.0 -0.08688" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="5.0" velocity="4.0" lower="-0.524" upper="0.524"/>
  </joint>
  <joint name="RWrj2" type="revolute">
    <parent link="RWrMot2"/>
    <child link="RWrMot3"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="5.0" velocity="4.0" lower="-1.395" upper="0.785375"/>
  </joint>
  <joint name="r_wrist_joint" type="fixed">
    <parent link="RWrMot3"/>
    <child link="r_wrist"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_arm_ft_joint" type="fixed">
    <parent link="LForearm"/>
    <child link="l_arm_ft"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_arm_ft_joint" type="fixed">
    <parent link="RForearm"/>
    <child link="r_arm_ft"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_leg_ft_joint" type="fixed">
    <parent link="LFoot"/>
    <child link="l_leg_ft"/>
    <origin xyz="0.0 0.0 -0.065" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_leg_ft_joint" type="fixed">
    <parent link="RFoot"/>
    <child link="r_leg_ft"/>
    <origin xyz="0.0 0.0 -0.065" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_handj" type="fixed">
    <parent link="RWrMot3"/>
    <child link="RSoftHand"/>
    <origin xyz="0.0 0.0 -0.07" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_handj" type="fixed">
    <parent link="LWrMot3"/>
    <child link="LSoftHand"/>
    <origin xyz="0.0 0.0 -0.07" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_hand_upper_right_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_hand_upper_right_link"/>
    <origin xyz="0.04 0.0 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_hand_upper_left_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_hand_upper_left_link"/>
    <origin xyz="0.04 0.0 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_hand_lower_right_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_hand_lower_right_link"/>
    <origin xyz="-0.04 0.0 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_hand_lower_left_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_hand_lower_left_link"/>
    <origin xyz="-0.04 0.0 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_hand_upper_right_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_hand_upper_right_link"/>
    <origin xyz="0.04 0.0 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_hand_upper_left_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_hand_upper_left_link"/>
    <origin xyz="0.04 0.0 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_hand_lower_right_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_hand_lower_right_link"/>
    <origin xyz="-0.04 0.0 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_hand_lower_left_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_hand_lower_left_link"/>
    <origin xyz="-0.04 0.0 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="imu_joint" type="fixed">
    <parent link="Waist"/>
    <child link="imu_link"/>
    <origin xyz="-0.072 -0.0068 0.044" rpy="1.57079632679 0.0 1.57079632679"/>
  </joint>
  <joint name="l_palm_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_palm"/>
    <origin xyz="0.0 -0.03 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
  </joint>
  <joint name="r_palm_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_palm"/>
    <origin xyz="0.0 0.03 0.0" rpy="1.5707963267948966 0.0 0.0"/>
  </joint>
  <joint name="l_palm_upper_left_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_palm_upper_left"/>
    <origin xyz="0.04 -0.03 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_palm_upper_right_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_palm_upper_right"/>
    <origin xyz="0.04 -0.03 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_palm_lower_right_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_palm_lower_right"/>
    <origin xyz="-0.04 -0.03 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_palm_lower_left_joint" type="fixed">
    <parent link="LSoftHand"/>
    <child link="l_palm_lower_left"/>
    <origin xyz="-0.04 -0.03 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_palm_upper_left_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_palm_upper_left"/>
    <origin xyz="0.04 0.03 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_palm_upper_right_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_palm_upper_right"/>
    <origin xyz="0.04 0.03 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_palm_lower_right_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_palm_lower_right"/>
    <origin xyz="-0.04 0.03 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_palm_lower_left_joint" type="fixed">
    <parent link="RSoftHand"/>
    <child link="r_palm_lower_left"/>
    <origin xyz="-0.04 0.03 0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_knee_joint" type="fixed">
    <parent link="LLowLeg"/>
    <child link="l_knee"/>
    <origin xyz="0.045 0.0 -0.03" rpy="0.0 -1.5707963267948966 0.0"/>
  </joint>
  <joint name="r_knee_joint" type="fixed">
    <parent link="RLowLeg"/>
    <child link="r_knee"/>
    <origin xyz="0.045 0.0 -0.03" rpy="0.0 -1.5707963267948966 0.0"/>
  </joint>
  <joint name="l_elbow_joint" type="fixed">
    <parent link="LElb"/>
    <child link="l_elbow"/>
    <origin xyz="-0.04 0.0 -0.02" rpy="-0.0 1.5707963267948966 0.0"/>
  </joint>
  <joint name="r_elbow_joint" type="fixed">
    <parent link="RElb"/>
    <child link="r_elbow"/>
    <origin xyz="-0.04 0.0 -0.02" rpy="-0.0 1.5707963267948966 0.0"/>
  </joint>
  <joint name="l_hip_joint" type="fixed">
    <parent link="Waist"/>
    <child link="l_hip"/>
    <origin xyz="0.0 0.0726 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_hip_joint" type="fixed">
    <parent link="Waist"/>
    <child link="r_hip"/>
    <origin xyz="0.0 -0.0726 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="l_shoulder_joint" type="fixed">
    <parent link="DWYTorso"/>
    <child link="l_shoulder"/>
    <origin xyz="-0.014976504 0.0825 0.15770847" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="r_shoulder_joint" type="fixed">
    <parent link="DWYTorso"/>
    <child link="r_shoulder"/>
    <origin xyz="-0.014976504 -0.0825 0.15770847" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
