<?xml version="1.0"?>
<!--
  Booster T1, 29 DoF: kinematics and inertials only, for ikeer.

  Written for this project from the figures Booster Robotics publishes in
  BoosterRobotics/booster_assets, robots/T1/T1_29dof.urdf (BSD-3-Clause, Copyright (c) 2025,
  BoosterRobotics; see NOTICE in this folder). Joint origins, axes, position / velocity /
  effort limits and link inertials carry the published values. Left out: meshes, visual
  elements, materials and the commented-out world joint. The primitive collision shapes
  (boxes, cylinders, the head sphere) are kept because they describe the sole and the limbs'
  envelope without any mesh.

  Joints: head 2 (yaw, pitch), arms 7 each (shoulder pitch / roll, elbow pitch / yaw, wrist
  pitch / yaw, hand roll), waist 1 (yaw), legs 6 each (hip pitch / roll / yaw, knee, ankle
  pitch / roll). The root link is Trunk (the chest); the Waist link below it carries the
  legs. robot.yaml in this folder lists the order of the joint vector q. Units: m, rad, kg,
  kg m^2, rad/s, N m.
-->
<robot name="booster_t1">
  <!-- Floating base: the pose of this link in the world is a separate input. -->
  <link name="Trunk">
    <inertial>
      <origin xyz="0.0551365401093076 -1.42058017623659e-06 0.105062332707657"/>
      <mass value="11.7"/>
      <inertia ixx="0.0915287235057927" ixy="-4.25369739206781e-07" ixz="0.000646360369011163" iyy="0.076778716903413" iyz="5.82340020271393e-07" izz="0.0556171053368987"/>
    </inertial>
    <collision>
      <origin xyz="0.06 0 0.12"/>
      <geometry>
        <box size="0.17 0.18 0.29"/>
      </geometry>
    </collision>
  </link>
  <joint name="AAHead_yaw" type="revolute">
    <parent link="Trunk"/>
    <child link="H1"/>
    <origin xyz="0.0625 0 0.243"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0472" upper="1.0472" velocity="12.56" effort="7"/>
  </joint>
  <link name="H1">
    <inertial>
      <origin xyz="-0.000508 -0.001403 0.057432"/>
      <mass value="0.44391"/>
      <inertia ixx="0.000224" ixy="3e-06" ixz="1e-06" iyy="0.000241" iyz="-2e-06" izz="0.00015"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.07"/>
      </geometry>
    </collision>
  </link>
  <joint name="Head_pitch" type="revolute">
    <parent link="H1"/>
    <child link="H2"/>
    <origin xyz="0 0 0.06185"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3491" upper="0.8552" velocity="12.56" effort="7"/>
  </joint>
  <link name="H2">
    <inertial>
      <origin xyz="0.007802 0.001262 0.098631"/>
      <mass value="0.631019"/>
      <inertia ixx="0.002025" ixy="-2.5e-05" ixz="4.6e-05" iyy="0.00192" iyz="3.6e-05" izz="0.001739"/>
    </inertial>
    <collision>
      <origin xyz="0.01 0 0.11"/>
      <geometry>
        <sphere radius="0.08"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Shoulder_Pitch" type="revolute">
    <parent link="Trunk"/>
    <child link="AL1"/>
    <origin xyz="0.0575 0.1063 0.219" rpy="0 0.00088113 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.29" upper="1.18" velocity="18" effort="18"/>
  </joint>
  <link name="AL1">
    <inertial>
      <origin xyz="-0.000677 0.044974 0"/>
      <mass value="0.53"/>
      <inertia ixx="0.001293" ixy="-1.7e-05" ixz="0" iyy="0.000293" iyz="0" izz="0.001367"/>
    </inertial>
    <collision>
      <origin xyz="0 0.047 0" rpy="0 1.5708 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.07"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Shoulder_Roll" type="revolute">
    <parent link="AL1"/>
    <child link="AL2"/>
    <origin xyz="0 0.047 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.577" upper="1.7055" velocity="18" effort="18"/>
  </joint>
  <link name="AL2">
    <inertial>
      <origin xyz="0.003862 0.037976 0"/>
      <mass value="0.16"/>
      <inertia ixx="0.000345" ixy="8e-06" ixz="0" iyy="0.000177" iyz="0" izz="0.000401"/>
    </inertial>
  </link>
  <joint name="Left_Elbow_Pitch" type="revolute">
    <parent link="AL2"/>
    <child link="AL3"/>
    <origin xyz="0.00025 0.0605 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.234" upper="2.234" velocity="18" effort="18"/>
  </joint>
  <link name="AL3">
    <inertial>
      <origin xyz="0 0.085353 -9.9e-05"/>
      <mass value="1.02"/>
      <inertia ixx="0.012869" ixy="0" ixz="0" iyy="0.000621" iyz="-2.4e-05" izz="0.012798"/>
    </inertial>
    <collision>
      <origin xyz="0 0.07 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.19"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Elbow_Yaw" type="revolute">
    <parent link="AL3"/>
    <child link="AL4"/>
    <origin xyz="0 0.1471 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.1402" upper="1.6844" velocity="18" effort="18"/>
  </joint>
  <link name="AL4">
    <inertial>
      <origin xyz="-0.00046851 0.062372 0.0015178"/>
      <mass value="0.557"/>
      <inertia ixx="0.001673" ixy="-1.2e-05" ixz="0" iyy="0.000214" iyz="4e-06" izz="0.001608"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Wrist_Pitch" type="revolute">
    <parent link="AL4"/>
    <child link="AL5"/>
    <origin xyz="0 0.105 0.00025"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5821" upper="2.5821" velocity="12.56" effort="7"/>
  </joint>
  <link name="AL5">
    <inertial>
      <origin xyz="-3.8402e-05 0.036076 0.0056711"/>
      <mass value="0.43402"/>
      <inertia ixx="0.000823" ixy="0" ixz="0" iyy="0.000216" iyz="9.8e-05" izz="0.000785"/>
    </inertial>
  </link>
  <joint name="Left_Wrist_Yaw" type="revolute">
    <parent link="AL5"/>
    <child link="AL6"/>
    <origin xyz="0 0.042 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8185" upper="1.4261" velocity="18" effort="18"/>
  </joint>
  <link name="AL6">
    <inertial>
      <origin xyz="-0.00072939 0.056578 -0.0056257"/>
      <mass value="0.47922"/>
      <inertia ixx="0.001171" ixy="-1.5e-05" ixz="-1e-06" iyy="0.000166" iyz="-1.5e-05" izz="0.001138"/>
    </inertial>
  </link>
  <joint name="Left_Hand_Roll" type="revolute">
    <parent link="AL6"/>
    <child link="left_hand_link"/>
    <origin xyz="0.00475 0.07 0.0015"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.758" upper="1.4285" velocity="12.56" effort="7"/>
  </joint>
  <link name="left_hand_link">
    <inertial>
      <origin xyz="-0.0067917 0.06373 0.011867"/>
      <mass value="0.30603"/>
      <inertia ixx="0.002302" ixy="2e-06" ixz="0" iyy="0.000307" iyz="-0.000108" izz="0.002439"/>
    </inertial>
    <collision>
      <origin xyz="0 0.1 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.15"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Shoulder_Pitch" type="revolute">
    <parent link="Trunk"/>
    <child link="AR1"/>
    <origin xyz="0.0575 -0.1063 0.219" rpy="0 0.00088113 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.29" upper="1.1868" velocity="18" effort="18"/>
  </joint>
  <link name="AR1">
    <inertial>
      <origin xyz="-0.000677 -0.044974 0"/>
      <mass value="0.53"/>
      <inertia ixx="0.001293" ixy="-1.7e-05" ixz="0" iyy="0.000293" iyz="0" izz="0.001367"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.047 0" rpy="0 1.5708 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.07"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Shoulder_Roll" type="revolute">
    <parent link="AR1"/>
    <child link="AR2"/>
    <origin xyz="0 -0.047 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.7055" upper="1.577" velocity="18" effort="18"/>
  </joint>
  <link name="AR2">
    <inertial>
      <origin xyz="0.003862 -0.037976 0"/>
      <mass value="0.16"/>
      <inertia ixx="0.000345" ixy="-8e-06" ixz="0" iyy="0.000177" iyz="0" izz="0.000401"/>
    </inertial>
  </link>
  <joint name="Right_Elbow_Pitch" type="revolute">
    <parent link="AR2"/>
    <child link="AR3"/>
    <origin xyz="0.00025 -0.0605 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.234" upper="2.234" velocity="18" effort="18"/>
  </joint>
  <link name="AR3">
    <inertial>
      <origin xyz="0 -0.085353 -9.9e-05"/>
      <mass value="1.02"/>
      <inertia ixx="0.012869" ixy="0" ixz="0" iyy="0.000621" iyz="2.4e-05" izz="0.012798"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.07 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.19"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Elbow_Yaw" type="revolute">
    <parent link="AR3"/>
    <child link="AR4"/>
    <origin xyz="0 -0.1471 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6844" upper="2.1402" velocity="18" effort="18"/>
  </joint>
  <link name="AR4">
    <inertial>
      <origin xyz="-0.0004573 -0.067734 0.0017465"/>
      <mass value="0.557"/>
      <inertia ixx="0.002292" ixy="1.4e-05" ixz="0" iyy="0.000234" iyz="-5e-06" izz="0.002223"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Wrist_Pitch" type="revolute">
    <parent link="AR4"/>
    <child link="AR5"/>
    <origin xyz="0 -0.105 0.00025"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5821" upper="2.5821" velocity="12.56" effort="7"/>
  </joint>
  <link name="AR5">
    <inertial>
      <origin xyz="3.7355e-05 -0.035638 0.0053147"/>
      <mass value="0.43402"/>
      <inertia ixx="0.000836" ixy="0" ixz="0" iyy="0.00022" iyz="-9.5e-05" izz="0.000797"/>
    </inertial>
  </link>
  <joint name="Right_Wrist_Yaw" type="revolute">
    <parent link="AR5"/>
    <child link="AR6"/>
    <origin xyz="0 -0.042 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4261" upper="1.8185" velocity="18" effort="18"/>
  </joint>
  <link name="AR6">
    <inertial>
      <origin xyz="-0.0011437 -0.056205 -0.0056621"/>
      <mass value="0.47922"/>
      <inertia ixx="0.001238" ixy="2.4e-05" ixz="-1e-06" iyy="0.000182" iyz="1.4e-05" izz="0.00121"/>
    </inertial>
  </link>
  <joint name="Right_Hand_Roll" type="revolute">
    <parent link="AR6"/>
    <child link="right_hand_link"/>
    <origin xyz="0.00475 -0.07 0.0015"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.4285" upper="0.758" velocity="12.56" effort="7"/>
  </joint>
  <link name="right_hand_link">
    <inertial>
      <origin xyz="-0.0047758 -0.064411 0.011992"/>
      <mass value="0.30603"/>
      <inertia ixx="0.002287" ixy="-2e-06" ixz="0" iyy="0.000292" iyz="-0.000102" izz="0.002418"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.1 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.15"/>
      </geometry>
    </collision>
  </link>
  <joint name="Waist" type="revolute">
    <parent link="Trunk"/>
    <child link="Waist"/>
    <origin xyz="0.0625 0 -0.1155"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="7.1" effort="25"/>
  </joint>
  <link name="Waist">
    <inertial>
      <origin xyz="0.002284 3e-06 0.007301"/>
      <mass value="2.581"/>
      <inertia ixx="0.005289" ixy="0" ixz="0.000207" iyy="0.005299" iyz="1e-06" izz="0.004821"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.1"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Hip_Pitch" type="revolute">
    <parent link="Waist"/>
    <child link="Hip_Pitch_Left"/>
    <origin xyz="0 0.106 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.002" upper="2.2166" velocity="15.2" effort="45"/>
  </joint>
  <link name="Hip_Pitch_Left">
    <inertial>
      <origin xyz="0.000534 -0.007296 -0.018083"/>
      <mass value="1.021"/>
      <inertia ixx="0.001805" ixy="6e-06" ixz="-1.5e-05" iyy="0.001421" iyz="8e-05" izz="0.001292"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 -0.02" rpy="0 1.5708 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.085"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Hip_Roll" type="revolute">
    <parent link="Hip_Pitch_Left"/>
    <child link="Hip_Roll_Left"/>
    <origin xyz="0 0 -0.02"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.57" velocity="7.1" effort="25"/>
  </joint>
  <link name="Hip_Roll_Left">
    <inertial>
      <origin xyz="0.001101 2.4e-05 -0.05375"/>
      <mass value="0.385"/>
      <inertia ixx="0.001517" ixy="0" ixz="1.7e-05" iyy="0.001743" iyz="0" izz="0.000515"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Hip_Yaw" type="revolute">
    <parent link="Hip_Roll_Left"/>
    <child link="Hip_Yaw_Left"/>
    <origin xyz="0 0 -0.081854"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="7.1" effort="25"/>
  </joint>
  <link name="Hip_Yaw_Left">
    <inertial>
      <origin xyz="-0.007233 0.000206 -0.089184"/>
      <mass value="2.166"/>
      <inertia ixx="0.025108" ixy="-7e-06" ixz="0.002094" iyy="0.025733" iyz="-5e-05" izz="0.002787"/>
    </inertial>
    <collision>
      <origin xyz="-0.015 0 -0.135" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.055" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Knee_Pitch" type="revolute">
    <parent link="Hip_Yaw_Left"/>
    <child link="Shank_Left"/>
    <origin xyz="-0.014 0 -0.134"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.1817" velocity="14.7" effort="60"/>
  </joint>
  <link name="Shank_Left">
    <inertial>
      <origin xyz="-0.006012 0.000259 -0.124318"/>
      <mass value="1.82"/>
      <inertia ixx="0.034618" ixy="1.1e-05" ixz="0.001561" iyy="0.034539" iyz="0.000197" izz="0.001934"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry>
        <box size="0.1 0.08 0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="Left_Ankle_Pitch" type="revolute">
    <parent link="Shank_Left"/>
    <child link="Ankle_Cross_Left"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.87" upper="0.35" velocity="12.9" effort="24"/>
  </joint>
  <link name="Ankle_Cross_Left">
    <inertial>
      <origin xyz="-0.003722 0 -0.007981"/>
      <mass value="0.073"/>
      <inertia ixx="1.2e-05" ixy="0" ixz="3e-06" iyy="2.9e-05" iyz="0" izz="2.5e-05"/>
    </inertial>
  </link>
  <joint name="Left_Ankle_Roll" type="revolute">
    <parent link="Ankle_Cross_Left"/>
    <child link="left_foot_link"/>
    <origin xyz="0 0.00025 -0.012"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.44" upper="0.44" velocity="12.9" effort="15"/>
  </joint>
  <link name="left_foot_link">
    <inertial>
      <origin xyz="-0.000249 0 -0.00914"/>
      <mass value="0.685"/>
      <inertia ixx="0.001738" ixy="0" ixz="-0.000147" iyy="0.002385" iyz="0" izz="0.002671"/>
    </inertial>
    <collision>
      <origin xyz="0.0101079 0 -0.0214208"/>
      <geometry>
        <box size="0.224868 0.1 0.04366"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Hip_Pitch" type="revolute">
    <parent link="Waist"/>
    <child link="Hip_Pitch_Right"/>
    <origin xyz="0 -0.106 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.002" upper="2.2166" velocity="15.2" effort="45"/>
  </joint>
  <link name="Hip_Pitch_Right">
    <inertial>
      <origin xyz="0.000534 0.007514 -0.018082"/>
      <mass value="1.021"/>
      <inertia ixx="0.001805" ixy="-8e-06" ixz="-1.5e-05" iyy="0.001421" iyz="-8.5e-05" izz="0.001292"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 -0.02" rpy="0 1.5708 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.085"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Hip_Roll" type="revolute">
    <parent link="Hip_Pitch_Right"/>
    <child link="Hip_Roll_Right"/>
    <origin xyz="0 0 -0.02"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.57" upper="0.2" velocity="7.1" effort="25"/>
  </joint>
  <link name="Hip_Roll_Right">
    <inertial>
      <origin xyz="0.001099 2.4e-05 -0.053748"/>
      <mass value="0.385"/>
      <inertia ixx="0.001517" ixy="0" ixz="1.7e-05" iyy="0.001743" iyz="0" izz="0.000515"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Hip_Yaw" type="revolute">
    <parent link="Hip_Roll_Right"/>
    <child link="Hip_Yaw_Right"/>
    <origin xyz="0 0 -0.081854"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="7.1" effort="25"/>
  </joint>
  <link name="Hip_Yaw_Right">
    <inertial>
      <origin xyz="-0.007191 -0.000149 -0.08922"/>
      <mass value="2.17"/>
      <inertia ixx="0.025137" ixy="6e-06" ixz="0.002086" iyy="0.025762" iyz="4.4e-05" izz="0.002787"/>
    </inertial>
    <collision>
      <origin xyz="-0.015 0 -0.135" rpy="1.5708 0 0"/>
      <geometry>
        <cylinder radius="0.055" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Knee_Pitch" type="revolute">
    <parent link="Hip_Yaw_Right"/>
    <child link="Shank_Right"/>
    <origin xyz="-0.014 0 -0.134"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.1817" velocity="14.7" effort="60"/>
  </joint>
  <link name="Shank_Right">
    <inertial>
      <origin xyz="-0.005741 -0.000541 -0.122602"/>
      <mass value="1.82"/>
      <inertia ixx="0.035098" ixy="-9e-06" ixz="0.001554" iyy="0.034958" iyz="-8.6e-05" izz="0.002039"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry>
        <box size="0.1 0.08 0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="Right_Ankle_Pitch" type="revolute">
    <parent link="Shank_Right"/>
    <child link="Ankle_Cross_Right"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.87" upper="0.35" velocity="12.9" effort="24"/>
  </joint>
  <link name="Ankle_Cross_Right">
    <inertial>
      <origin xyz="-0.003722 0 -0.007981"/>
      <mass value="0.073"/>
      <inertia ixx="1.2e-05" ixy="0" ixz="3e-06" iyy="2.9e-05" iyz="0" izz="2.5e-05"/>
    </inertial>
  </link>
  <joint name="Right_Ankle_Roll" type="revolute">
    <parent link="Ankle_Cross_Right"/>
    <child link="right_foot_link"/>
    <origin xyz="0 -0.00025 -0.012"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.44" upper="0.44" velocity="12.9" effort="15"/>
  </joint>
  <link name="right_foot_link">
    <inertial>
      <origin xyz="-0.000248 0 -0.00914"/>
      <mass value="0.685"/>
      <inertia ixx="0.001738" ixy="0" ixz="-0.000147" iyy="0.002385" iyz="0" izz="0.002671"/>
    </inertial>
    <collision>
      <origin xyz="0.0101079 0 -0.0214208"/>
      <geometry>
        <box size="0.224868 0.1 0.04366"/>
      </geometry>
    </collision>
  </link>
</robot>
