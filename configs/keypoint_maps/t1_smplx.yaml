# Keypoint map: Booster T1 (29 DoF) <- SMPL-X, for the retargeting stages (ik_init, refine).
# Loaded by retarget::KeypointMap; retarget/keypoint_map.h documents every key and convention.
# Written like g1_smplx.yaml (read its comments first); what differs on the T1:
#   root: the T1's floating base is its Trunk (chest). The root keypoint is pelvis_center
#     (robot.yaml), the Waist joint's origin on the Trunk, tracking the human pelvis, so the
#     Trunk's orientation follows the pelvis; hips and shoulders hang rigidly from it. The
#     chest's twist against the pelvis is therefore not reproduced (the single waist yaw
#     stays near zero) - the price of a chest root in a map whose root follows the pelvis.
#   head <- head: the T1 has a head (yaw, pitch); rotation only, on the pitch link H2.
#   arms: shoulder pitch / roll, then Elbow_Pitch (the upper arm's twist, axis along the arm),
#     Elbow_Yaw (the elbow's bend), Wrist_Pitch (the forearm's twist), Wrist_Yaw, Hand_Roll.
#     shoulder <- AL2 (where pitch and roll meet) with the upper arm's orientation (AL3, after
#     the twist); elbow <- AL4 with the forearm's (AL5); wrist <- AL6 with the hand's.
#   legs: hip pitch / roll / yaw, knee, ankle pitch / roll, as the G1.
robot: booster_t1
stages: [ik_init, refine]

# The T1 pose matching the SMPL-X rest pose: zero is already a T-pose (arms straight out
# sideways, legs straight); shoulder roll 0.25 lowers the arms to the rest skeleton's ~14 deg
# below horizontal.
calibration_pose:
  Left_Shoulder_Roll: -0.25
  Right_Shoulder_Roll: 0.25

root_scale: auto
chains:
  left_leg: auto
  right_leg: auto
  left_arm: auto
  right_arm: auto

keypoints:
  pelvis:
    human: pelvis
    robot: pelvis_center
    weights:
      ik_init: {position: 1000, rotation: 10}
      refine: {position: 100, rotation: 5}
  head:
    human: head
    robot: H2
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 0, rotation: 5}
      refine: {position: 0, rotation: 5}
  left_hip:
    human: left_hip
    robot: Hip_Roll_Left
    robot_rotation: Hip_Yaw_Left
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_knee:
    human: left_knee
    robot: Shank_Left
    parent: left_hip
    chain: left_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_ankle:
    human: left_ankle
    robot: left_foot_link
    parent: left_knee
    chain: left_leg
    weights:
      ik_init: {position: 1000, rotation: 50}
      refine: {position: 100, rotation: 50}
  right_hip:
    human: right_hip
    robot: Hip_Roll_Right
    robot_rotation: Hip_Yaw_Right
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_knee:
    human: right_knee
    robot: Shank_Right
    parent: right_hip
    chain: right_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_ankle:
    human: right_ankle
    robot: right_foot_link
    parent: right_knee
    chain: right_leg
    weights:
      ik_init: {position: 1000, rotation: 50}
      refine: {position: 100, rotation: 50}
  left_shoulder:
    human: left_shoulder
    robot: AL2
    robot_rotation: AL3
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_elbow:
    human: left_elbow
    robot: AL4
    robot_rotation: AL5
    parent: left_shoulder
    chain: left_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_wrist:
    human: left_wrist
    robot: AL6
    robot_rotation: left_hand_link
    parent: left_elbow
    chain: left_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_shoulder:
    human: right_shoulder
    robot: AR2
    robot_rotation: AR3
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_elbow:
    human: right_elbow
    robot: AR4
    robot_rotation: AR5
    parent: right_shoulder
    chain: right_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_wrist:
    human: right_wrist
    robot: AR6
    robot_rotation: right_hand_link
    parent: right_elbow
    chain: right_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}

metrics:
  g_mpjpe: [left_hip, right_hip, left_knee, right_knee, left_ankle, right_ankle,
            left_shoulder, right_shoulder, left_elbow, right_elbow, left_wrist, right_wrist]
  jerk: [left_wrist, right_wrist, left_ankle, right_ankle]
  # The head replaces the G1's torso: the T1's Trunk is the root, which does not move against
  # itself.
  energy: [head, left_shoulder, left_elbow, left_wrist, right_shoulder, right_elbow, right_wrist]
  align:
    - {keypoint: head, link: H2, scale: root}
    - {keypoint: left_shoulder, link: AL3, scale: left_arm}
    - {keypoint: right_shoulder, link: AR3, scale: right_arm}
    - {keypoint: left_elbow, link: AL4, scale: left_arm}
    - {keypoint: right_elbow, link: AR4, scale: right_arm}
    - {keypoint: left_wrist, link: AL6, scale: left_arm}
    - {keypoint: right_wrist, link: AR6, scale: right_arm}
