# Keypoint map: Unitree G1 (29 DoF) <- SMPL-X. Loaded by retarget::KeypointMap (see
# retarget/keypoint_map.h for every key and the conventions).
robot: unitree_g1_29dof
stages: [ik_init, refine]

calibration_pose:
  left_shoulder_roll_joint: 1.37
  right_shoulder_roll_joint: -1.37
  left_elbow_joint: 1.5708
  right_elbow_joint: 1.5708

root_scale: auto
chains:
  left_leg: auto
  right_leg: auto
  left_arm: auto
  right_arm: auto

keypoints:
  pelvis:
    human: pelvis
    robot: pelvis
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 100, rotation: 5}
  torso:
    human: spine3
    robot: torso_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 0, rotation: 10}
      refine: {position: 0, rotation: 10}
  left_hip:
    human: left_hip
    robot: left_hip_roll_link
    robot_rotation: left_hip_yaw_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_knee:
    human: left_knee
    robot: left_knee_link
    parent: left_hip
    chain: left_leg
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_ankle:
    human: left_ankle
    robot: left_ankle_roll_link
    parent: left_knee
    chain: left_leg
    weights:
      ik_init: {position: 100, rotation: 50}
      refine: {position: 100, rotation: 50}
  right_hip:
    human: right_hip
    robot: right_hip_roll_link
    robot_rotation: right_hip_yaw_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_knee:
    human: right_knee
    robot: right_knee_link
    parent: right_hip
    chain: right_leg
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_ankle:
    human: right_ankle
    robot: right_ankle_roll_link
    parent: right_knee
    chain: right_leg
    weights:
      ik_init: {position: 100, rotation: 50}
      refine: {position: 100, rotation: 50}
  left_shoulder:
    human: left_shoulder
    robot: left_shoulder_roll_link
    robot_rotation: left_shoulder_yaw_link
    parent: torso
    chain: rigid
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_elbow:
    human: left_elbow
    robot: left_elbow_link
    parent: left_shoulder
    chain: left_arm
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_wrist:
    human: left_wrist
    robot: left_wrist_yaw_link
    parent: left_elbow
    chain: left_arm
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_shoulder:
    human: right_shoulder
    robot: right_shoulder_roll_link
    robot_rotation: right_shoulder_yaw_link
    parent: torso
    chain: rigid
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_elbow:
    human: right_elbow
    robot: right_elbow_link
    parent: right_shoulder
    chain: right_arm
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_wrist:
    human: right_wrist
    robot: right_wrist_yaw_link
    parent: right_elbow
    chain: right_arm
    weights:
      ik_init: {position: 10, rotation: 10}
      refine: {position: 10, rotation: 10}
