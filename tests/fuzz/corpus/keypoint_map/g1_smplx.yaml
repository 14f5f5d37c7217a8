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
