# Keypoint map: Unitree G1 (29 DoF) <- SMPL-X, for the retargeting stages (ik_init, refine).
# Loaded by retarget::KeypointMap; retarget/keypoint_map.h documents every key and convention.
#
# Mapping (after GMR's smplx_to_g1, adapted; robot link or point <- SMPL-X joint):
#   pelvis <- pelvis            root: its orientation is inherited, its position solved for.
#   torso_link <- spine3        orientation only: the G1 waist (yaw/roll/pitch) is one joint
#                               group, so the chest orientation is what it can follow; its
#                               origin sits 4 cm above the pelvis, nowhere near spine3.
#   hip_roll links <- hips      position at the roll link's origin, rigid to the pelvis (both
#                               skeletons hold the hip rigidly in the pelvis); orientation on
#                               hip_yaw_link, the first link that carries the thigh's twist.
#   knee links <- knees         shank; position on the knee axis.
#   ankle_roll links <- ankles  the foot's pose (position and orientation). Chosen over GMR's
#                               "toe point <- foot": the SMPL-X foot joint (ball of the foot,
#                               ~6 cm above the floor) has no fixed counterpart on the G1's sole,
#                               whose toe point lies 10 deg lower and 4 cm wider of the ankle, so
#                               tracking it would fight the ankle orientation. The ankle links
#                               are on the robot's feet, so they anchor the soles to the ground.
#   shoulder_roll links <- shoulders   position at the shoulder centre, rigid to the torso (the
#                               G1 cannot shrug; the human collar joints are not mapped);
#                               orientation on shoulder_yaw_link (the upper arm incl. twist).
#   elbow links <- elbows       forearm; position on the elbow axis.
#   wrist_yaw links <- wrists   the hand's pose; the yaw link's origin is the G1's wrist centre.
#   head: not mapped. The G1's head is fixed to the torso, so the human neck/head can only be
#   followed through the torso, which spine3 already drives. Hand centres (robot.yaml) are
#   left for a finger-aware map (they need SMPL-X hand joints, off by default in human_fk).
#
# Weights: ik_init favours positions (hands and feet where the scaled human puts them) with
# rotations to fix twist and the foot's attitude; the ankles (feet) weigh most because contact
# and skating are judged on them. The refine weights are a starting point for ikeer_refine.
# The hips' and knees' refine rotation weight is 1, not 10: their rotation targets are the
# human thigh's and shin's, which disagree with level, grounded feet when the pelvis the robot
# inherits is tilted (CMU 01_01 stands with its hip line tilted 4.1 deg): at 10 they held the
# left sole 1.3 mm in the floor and the right 1.2 mm above it on every contact frame; at 1,
# 0.8 / 0.3 mm, with the legs' twist still held (issue #13).
robot: unitree_g1_29dof
stages: [ik_init, refine]

# The G1 pose matching the SMPL-X rest pose (T-pose: legs straight, arms out sideways, palms
# down, elbows straight). G1 zero already has straight vertical legs. Arms: shoulder roll lifts
# the arm sideways; 1.37 rather than pi/2 because the SMPL-X neutral rest skeleton's upper arms
# point ~12 deg below horizontal (left 16, right 8). Elbow pi/2 is straight (its zero is a 90
# deg bend). Only evaluated by FK: no joint-limit check applies.
calibration_pose:
  left_shoulder_roll_joint: 1.37
  right_shoulder_roll_joint: -1.37
  left_elbow_joint: 1.5708
  right_elbow_joint: 1.5708

# Human -> robot scale per chain: auto = robot segment lengths / the subject's bone lengths
# (retarget/human_scaling.h); give a number to override. The root (pelvis trajectory) scale
# defaults to the mean of the leg chains.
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
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 1}
  left_knee:
    human: left_knee
    robot: left_knee_link
    parent: left_hip
    chain: left_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 1}
  left_ankle:
    human: left_ankle
    robot: left_ankle_roll_link
    parent: left_knee
    chain: left_leg
    weights:
      ik_init: {position: 1000, rotation: 50}
      refine: {position: 100, rotation: 50}
  right_hip:
    human: right_hip
    robot: right_hip_roll_link
    robot_rotation: right_hip_yaw_link
    parent: pelvis
    chain: rigid
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 1}
  right_knee:
    human: right_knee
    robot: right_knee_link
    parent: right_hip
    chain: right_leg
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 1}
  right_ankle:
    human: right_ankle
    robot: right_ankle_roll_link
    parent: right_knee
    chain: right_leg
    weights:
      ik_init: {position: 1000, rotation: 50}
      refine: {position: 100, rotation: 50}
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
  left_wrist:
    human: left_wrist
    robot: left_wrist_yaw_link
    parent: left_elbow
    chain: left_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}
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
  right_wrist:
    human: right_wrist
    robot: right_wrist_yaw_link
    parent: right_elbow
    chain: right_arm
    weights:
      ik_init: {position: 100, rotation: 10}
      refine: {position: 10, rotation: 10}

# The point sets of the metrics and of the energy envelope (metrics.md), by keypoint name
# (retarget/keypoint_map.h documents the keys). A robot with fewer or more limbs lists its own.
metrics:
  # G_MPJPE (retarget_metrics, robot_attributes' pose_error): PHUMA's 12 keypoints.
  g_mpjpe: [left_hip, right_hip, left_knee, right_knee, left_ankle, right_ankle,
            left_shoulder, right_shoulder, left_elbow, right_elbow, left_wrist, right_wrist]
  # Jerk: the tracked points of the hands and feet.
  jerk: [left_wrist, right_wrist, left_ankle, right_ankle]
  # The upper-body motion energy E_m: the tracked points of these keypoints, stacked, relative
  # to the pelvis (p - p_WR: gestures, not root sway or shake; the energy_envelope loss,
  # ikeer_refine's ncc_before / ncc_after and retarget_metrics' ncc_robot all use it).
  energy: [torso, left_shoulder, left_elbow, left_wrist, right_shoulder, right_elbow, right_wrist]
  # Align and L1 diversity: the robot links (or robot.yaml points) standing for the upper-body
  # joints U, pelvis-relative; `keypoint` gives the human joint (its BEAT2 mean speed
  # normalises the link in the streaming metric, times the scale of chain `scale`, `root` for
  # the root scale). The shoulders are the yaw links' origins, where the upper arm turns.
  align:
    - {keypoint: torso, link: torso_link, scale: root}
    - {keypoint: left_shoulder, link: left_shoulder_yaw_link, scale: left_arm}
    - {keypoint: right_shoulder, link: right_shoulder_yaw_link, scale: right_arm}
    - {keypoint: left_elbow, link: left_elbow_link, scale: left_arm}
    - {keypoint: right_elbow, link: right_elbow_link, scale: right_arm}
    - {keypoint: left_wrist, link: left_wrist_yaw_link, scale: left_arm}
    - {keypoint: right_wrist, link: right_wrist_yaw_link, scale: right_arm}
