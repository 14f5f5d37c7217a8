# Unitree H1 (19 DoF) as ikeer sees it. Loaded by retarget::LoadRobotDescription; the format is
# documented in retarget/robot_description.h and README "Adding a robot".
#
# `joints` is the order of the joint vector q everywhere in ikeer (trajectories, IK, limits,
# shards): the order of Unitree's h1.urdf and h1.xml (MJCF), which GMR and unitree_rl_gym use.
# (The H1's low-level motor ids are numbered differently; map by name when deploying.)
name: unitree_h1
urdf: h1.urdf        # relative to this file
root_link: pelvis    # floating base; its world pose is a separate input to FK
collision: collision.yaml  # self-collision capsules (robot_attributes filter)

joints:
  - left_hip_yaw_joint         # 0
  - left_hip_roll_joint        # 1
  - left_hip_pitch_joint       # 2
  - left_knee_joint            # 3
  - left_ankle_joint           # 4   single axis (pitch): the H1 has no ankle roll
  - right_hip_yaw_joint        # 5
  - right_hip_roll_joint       # 6
  - right_hip_pitch_joint      # 7
  - right_knee_joint           # 8
  - right_ankle_joint          # 9
  - torso_joint                # 10  yaw
  - left_shoulder_pitch_joint  # 11
  - left_shoulder_roll_joint   # 12
  - left_shoulder_yaw_joint    # 13
  - left_elbow_joint           # 14  no wrist: the forearm ends the arm
  - right_shoulder_pitch_joint # 15
  - right_shoulder_roll_joint  # 16
  - right_shoulder_yaw_joint   # 17
  - right_elbow_joint          # 18

# Sole geometry: the URDF's foot collision box on each ankle_link, centred (0.05, 0, -0.05),
# 0.28 x 0.03 x 0.024 m: the sole is its bottom face, z = -0.05 - 0.012 = -0.062, from
# x = -0.09 (heel) to 0.19 (toe), y = +-0.015. "outer" is the side away from the midline.
# Chest centre: between the shoulder pitch joints (z = 0.42999 on torso_link), on the torso
# yaw axis (torso_link's origin is the pelvis origin, so the link origin does not move).
# Hand centre: the end of the URDF's forearm collision cylinder on elbow_link (axis x, centre
# x = 0.125, length 0.09), where the H1 without hands ends.
points:
  left_toe:          {link: left_ankle_link, p: [0.19, 0.0, -0.062]}
  left_heel:         {link: left_ankle_link, p: [-0.09, 0.0, -0.062]}
  left_toe_outer:    {link: left_ankle_link, p: [0.19, 0.015, -0.062]}
  left_toe_inner:    {link: left_ankle_link, p: [0.19, -0.015, -0.062]}
  left_heel_outer:   {link: left_ankle_link, p: [-0.09, 0.015, -0.062]}
  left_heel_inner:   {link: left_ankle_link, p: [-0.09, -0.015, -0.062]}
  right_toe:         {link: right_ankle_link, p: [0.19, 0.0, -0.062]}
  right_heel:        {link: right_ankle_link, p: [-0.09, 0.0, -0.062]}
  right_toe_outer:   {link: right_ankle_link, p: [0.19, -0.015, -0.062]}
  right_toe_inner:   {link: right_ankle_link, p: [0.19, 0.015, -0.062]}
  right_heel_outer:  {link: right_ankle_link, p: [-0.09, -0.015, -0.062]}
  right_heel_inner:  {link: right_ankle_link, p: [-0.09, 0.015, -0.062]}
  chest_center:      {link: torso_link, p: [0.0, 0.0, 0.43]}
  left_hand_center:  {link: left_elbow_link, p: [0.17, 0.0, 0.0]}
  right_hand_center: {link: right_elbow_link, p: [0.17, 0.0, 0.0]}

feet:
  left:
    link: left_ankle_link
    toe: left_toe
    heel: left_heel
    contact_points: [left_toe_outer, left_toe_inner, left_heel_inner, left_heel_outer]
  right:
    link: right_ankle_link
    toe: right_toe
    heel: right_heel
    contact_points: [right_toe_outer, right_toe_inner, right_heel_inner, right_heel_outer]
