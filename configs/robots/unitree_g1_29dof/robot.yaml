# Unitree G1, 29 DoF (rev 1.0) as ikeer sees it. Loaded by retarget::LoadRobotDescription.
#
# `joints` is the order of the joint vector q everywhere in ikeer (trajectories, IK, limits):
# it is Unitree's SDK motor order 0-28, so a q row can be sent to the robot as it is.
# `points` are named points fixed to a link (coordinates in that link's frame, metres); they
# are declared here, not in code, so a new keypoint or contact point needs no rebuild.
name: unitree_g1_29dof
urdf: g1_29dof.urdf  # relative to this file
root_link: pelvis    # floating base; its world pose is a separate input to FK
collision: collision.yaml  # self-collision capsules (robot_attributes filter)

joints:
  - left_hip_pitch_joint       # 0
  - left_hip_roll_joint        # 1
  - left_hip_yaw_joint         # 2
  - left_knee_joint            # 3
  - left_ankle_pitch_joint     # 4
  - left_ankle_roll_joint      # 5
  - right_hip_pitch_joint      # 6
  - right_hip_roll_joint       # 7
  - right_hip_yaw_joint        # 8
  - right_knee_joint           # 9
  - right_ankle_pitch_joint    # 10
  - right_ankle_roll_joint     # 11
  - waist_yaw_joint            # 12
  - waist_roll_joint           # 13
  - waist_pitch_joint          # 14
  - left_shoulder_pitch_joint  # 15
  - left_shoulder_roll_joint   # 16
  - left_shoulder_yaw_joint    # 17
  - left_elbow_joint           # 18
  - left_wrist_roll_joint      # 19
  - left_wrist_pitch_joint     # 20
  - left_wrist_yaw_joint       # 21
  - right_shoulder_pitch_joint # 22
  - right_shoulder_roll_joint  # 23
  - right_shoulder_yaw_joint   # 24
  - right_elbow_joint          # 25
  - right_wrist_roll_joint     # 26
  - right_wrist_pitch_joint    # 27
  - right_wrist_yaw_joint      # 28

# Sole geometry comes from Unitree's MJCF (g1_29dof_rev_1_0.xml): each ankle_roll_link carries
# four contact spheres of radius 0.005 centred at x = 0.12 (front) / -0.05 (back),
# y = +-0.03 (front) / +-0.025 (back), z = -0.03. The sole is the spheres' lowest point,
# z = -0.03 - 0.005 = -0.035. Toe and heel are the front / back pairs' midpoints on the sole.
# "outer" is the side away from the body's midline (+y for the left foot, -y for the right).
# Hand centre: the rubber hand's centre of mass from the URDF inertial, rounded to the mm.
points:
  left_toe:             {link: left_ankle_roll_link, p: [0.12, 0.0, -0.035]}
  left_heel:            {link: left_ankle_roll_link, p: [-0.05, 0.0, -0.035]}
  left_toe_outer:       {link: left_ankle_roll_link, p: [0.12, 0.03, -0.035]}
  left_toe_inner:       {link: left_ankle_roll_link, p: [0.12, -0.03, -0.035]}
  left_heel_outer:      {link: left_ankle_roll_link, p: [-0.05, 0.025, -0.035]}
  left_heel_inner:      {link: left_ankle_roll_link, p: [-0.05, -0.025, -0.035]}
  right_toe:            {link: right_ankle_roll_link, p: [0.12, 0.0, -0.035]}
  right_heel:           {link: right_ankle_roll_link, p: [-0.05, 0.0, -0.035]}
  right_toe_outer:      {link: right_ankle_roll_link, p: [0.12, -0.03, -0.035]}
  right_toe_inner:      {link: right_ankle_roll_link, p: [0.12, 0.03, -0.035]}
  right_heel_outer:     {link: right_ankle_roll_link, p: [-0.05, -0.025, -0.035]}
  right_heel_inner:     {link: right_ankle_roll_link, p: [-0.05, 0.025, -0.035]}
  left_hand_center:     {link: left_rubber_hand, p: [0.054, -0.003, 0.002]}
  right_hand_center:    {link: right_rubber_hand, p: [0.054, 0.003, 0.002]}

# Each foot: the link it is, the toe and heel points (foot-contact metrics) and the sole's
# contact points (its support polygon, in order around the sole).
feet:
  left:
    link: left_ankle_roll_link
    toe: left_toe
    heel: left_heel
    contact_points: [left_toe_outer, left_toe_inner, left_heel_inner, left_heel_outer]
  right:
    link: right_ankle_roll_link
    toe: right_toe
    heel: right_heel
    contact_points: [right_toe_outer, right_toe_inner, right_heel_inner, right_heel_outer]
