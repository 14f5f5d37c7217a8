# Keypoint map: Unitree H1 (19 DoF) <- SMPL-X, for the retargeting stages (ik_init, refine).
# Loaded by retarget::KeypointMap; retarget/keypoint_map.h documents every key and convention.
# Written like g1_smplx.yaml (read its comments first); what differs on the H1:
#   hips: the H1's hip is yaw -> roll -> pitch and the pitch motor sits 0.115 m outward of the
#     roll joint; the thigh hangs from the hip_pitch_link origin, so the hip keypoint is there
#     (rigid to the pelvis) with the thigh's orientation (pitch link: it carries the twist).
#   ankles: one axis (pitch) only; the ankle link still carries the foot's pose, with a lower
#     rotation weight since the foot cannot roll.
#   torso <- spine3: the H1's torso_link origin is the pelvis origin (the torso yaw axis runs
#     through it), so the keypoint's tracked point is chest_center (robot.yaml) between the
#     shoulders: rotation-only for the IK, the chest's motion for the metrics.
#   hands <- wrists: no wrist; the human wrist is tracked by hand_center, the end of the
#     forearm (position only; the forearm's orientation is the elbow keypoint's).
robot: unitree_h1
stages: [ik_init, refine]

# The H1 pose matching the SMPL-X rest pose (T-pose, arms ~12 deg below horizontal). Zero has
# straight legs and hanging arms with the forearms pointing forward (elbow zero is a 90 deg
# bend), like the G1: shoulder roll 1.37 lifts the arm sideways, elbow pi/2 is straight.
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
      ik_init: {position: 1000, rotation: 10}
      refine: {position: 100, rotation: 5}
  torso:
    human: spine3
    robot: chest_center
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 0, rotation: 10}
      refine: {position: 0, rotation: 10}
  left_hip:
    human: left_hip
    robot: left_hip_pitch_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_knee:
    human: left_knee
    robot: left_knee_link
    parent: left_hip
    chain: left_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_ankle:
    human: left_ankle
    robot: left_ankle_link
    parent: left_knee
    chain: left_leg
    weights:
      ik_init: {position: 1000, rotation: 20}
      refine: {position: 100, rotation: 20}
  right_hip:
    human: right_hip
    robot: right_hip_pitch_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_knee:
    human: right_knee
    robot: right_knee_link
    parent: right_hip
    chain: right_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_ankle:
    human: right_ankle
    robot: right_ankle_link
    parent: right_knee
    chain: right_leg
    weights:
      ik_init: {position: 1000, rotation: 20}
      refine: {position: 100, rotation: 20}
  left_shoulder:
    human: left_shoulder
    robot: left_shoulder_roll_link
    robot_rotation: left_shoulder_yaw_link
    parent: torso
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_elbow:
    human: left_elbow
    robot: left_elbow_link
    parent: left_shoulder
    chain: left_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  left_hand:
    human: left_wrist
    robot: left_hand_center
    parent: left_elbow
    chain: left_arm
    weights:
      ik_init: {position: 100, rotation: 0}
      refine: {position: 10, rotation: 0}
  right_shoulder:
    human: right_shoulder
    robot: right_shoulder_roll_link
    robot_rotation: right_shoulder_yaw_link
    parent: torso
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_elbow:
    human: right_elbow
    robot: right_elbow_link
    parent: right_shoulder
    chain: right_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
  right_hand:
    human: right_wrist
    robot: right_hand_center
    parent: right_elbow
    chain: right_arm
    weights:
      ik_init: {position: 100, rotation: 0}
      refine: {position: 10, rotation: 0}

metrics:
  # PHUMA's 12 G_MPJPE keypoints; the H1's wrists are its hand centres.
  g_mpjpe: [left_hip, right_hip, left_knee, right_knee, left_ankle, right_ankle,
            left_shoulder, right_shoulder, left_elbow, right_elbow, left_hand, right_hand]
  jerk: [left_hand, right_hand, left_ankle, right_ankle]
  energy: [torso, left_shoulder, left_elbow, left_hand, right_shoulder, right_elbow, right_hand]
  align:
    - {keypoint: torso, link: chest_center, scale: root}
    - {keypoint: left_shoulder, link: left_shoulder_yaw_link, scale: left_arm}
    - {keypoint: right_shoulder, link: right_shoulder_yaw_link, scale: right_arm}
    - {keypoint: left_elbow, link: left_elbow_link, scale: left_arm}
    - {keypoint: right_elbow, link: right_elbow_link, scale: right_arm}
    - {keypoint: left_hand, link: left_hand_center, scale: left_arm}
    - {keypoint: right_hand, link: right_hand_center, scale: right_arm}
