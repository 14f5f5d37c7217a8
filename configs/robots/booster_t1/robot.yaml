# Booster T1 (29 DoF) as ikeer sees it. Loaded by retarget::LoadRobotDescription; the format is
# documented in retarget/robot_description.h and README "Adding a robot".
#
# `joints` is the order of the joint vector q everywhere in ikeer (trajectories, IK, limits,
# shards): the order of Booster's T1_29dof.urdf (head, left arm, right arm, waist, left leg,
# right leg).
name: booster_t1
urdf: t1_29dof.urdf  # relative to this file
root_link: Trunk     # the T1's floating base is its chest; the Waist link below carries the legs
collision: collision.yaml  # self-collision capsules (robot_attributes filter)

joints:
  - AAHead_yaw             # 0   head
  - Head_pitch             # 1
  - Left_Shoulder_Pitch    # 2   left arm
  - Left_Shoulder_Roll     # 3
  - Left_Elbow_Pitch       # 4   upper-arm twist (axis along the arm)
  - Left_Elbow_Yaw         # 5   the elbow's bend
  - Left_Wrist_Pitch       # 6   forearm twist
  - Left_Wrist_Yaw         # 7
  - Left_Hand_Roll         # 8
  - Right_Shoulder_Pitch   # 9   right arm
  - Right_Shoulder_Roll    # 10
  - Right_Elbow_Pitch      # 11
  - Right_Elbow_Yaw        # 12
  - Right_Wrist_Pitch      # 13
  - Right_Wrist_Yaw        # 14
  - Right_Hand_Roll        # 15
  - Waist                  # 16  yaw
  - Left_Hip_Pitch         # 17  left leg
  - Left_Hip_Roll          # 18
  - Left_Hip_Yaw           # 19
  - Left_Knee_Pitch        # 20
  - Left_Ankle_Pitch       # 21
  - Left_Ankle_Roll        # 22
  - Right_Hip_Pitch        # 23  right leg
  - Right_Hip_Roll         # 24
  - Right_Hip_Yaw          # 25
  - Right_Knee_Pitch       # 26
  - Right_Ankle_Pitch      # 27
  - Right_Ankle_Roll       # 28

# pelvis_center: the Waist joint's origin on Trunk (the waist yaw axis meets the hip line
# there), the point that tracks the human pelvis (the root must be on the root link).
# Sole geometry: the URDF's (and MJCF's) foot collision box on each foot_link, centred
# (0.0101079, 0, -0.0214208), 0.224868 x 0.1 x 0.04366 m: the sole is its bottom face,
# z = -0.0433, from x = -0.1023 (heel) to 0.1225 (toe), y = +-0.05.
# Hand centre: the centre of the URDF hand collision cylinder on hand_link (y = +-0.1).
points:
  pelvis_center:     {link: Trunk, p: [0.0625, 0.0, -0.1155]}
  left_toe:          {link: left_foot_link, p: [0.1225, 0.0, -0.0433]}
  left_heel:         {link: left_foot_link, p: [-0.1023, 0.0, -0.0433]}
  left_toe_outer:    {link: left_foot_link, p: [0.1225, 0.05, -0.0433]}
  left_toe_inner:    {link: left_foot_link, p: [0.1225, -0.05, -0.0433]}
  left_heel_outer:   {link: left_foot_link, p: [-0.1023, 0.05, -0.0433]}
  left_heel_inner:   {link: left_foot_link, p: [-0.1023, -0.05, -0.0433]}
  right_toe:         {link: right_foot_link, p: [0.1225, 0.0, -0.0433]}
  right_heel:        {link: right_foot_link, p: [-0.1023, 0.0, -0.0433]}
  right_toe_outer:   {link: right_foot_link, p: [0.1225, -0.05, -0.0433]}
  right_toe_inner:   {link: right_foot_link, p: [0.1225, 0.05, -0.0433]}
  right_heel_outer:  {link: right_foot_link, p: [-0.1023, -0.05, -0.0433]}
  right_heel_inner:  {link: right_foot_link, p: [-0.1023, 0.05, -0.0433]}
  left_hand_center:  {link: left_hand_link, p: [0.0, 0.1, 0.0]}
  right_hand_center: {link: right_hand_link, p: [0.0, -0.1, 0.0]}

feet:
  left:
    link: left_foot_link
    toe: left_toe
    heel: left_heel
    contact_points: [left_toe_outer, left_toe_inner, left_heel_inner, left_heel_outer]
  right:
    link: right_foot_link
    toe: right_toe
    heel: right_heel
    contact_points: [right_toe_outer, right_toe_inner, right_heel_inner, right_heel_outer]
