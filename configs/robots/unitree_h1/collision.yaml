# Self-collision capsules of the Unitree H1 (19 DoF), for the robot_attributes filter.
# Loaded by filters::CollisionModel (filters/collision_model.h documents the format); robot.yaml
# points here with `collision: collision.yaml`. Written like the G1's
# (configs/robots/unitree_g1_29dof/collision.yaml): the maker publishes meshes or a few
# primitives, so
#  - bone capsules run from a link's origin (its joint) to the next joint origin down the chain;
#  - radii are the URDF's collision primitives where it has one on that link (noted), else the
#    inertia-equivalent radius r = sqrt(2 I_min / m) of the link's URDF inertial;
#  - a link without a bone gets its URDF primitive, or a capsule along the principal axis of
#    I_min through its CoM, L = sqrt(12 I_mid / m - 3 r^2) long overall;
#  - the feet span the URDF foot box, their bottom on the sole.
# Links without a capsule are small housings inside their neighbours' end caps.
# Generated once by the project from the URDF in this folder; `ikeer robot-check` checks that
# the zero and calibration poses are collision-free.
capsules:
  # r 0.07 from the URDF primitive; spans the hip yaw joints (y +-0.0875)
  pelvis:
    - {a: [0.0, -0.090, -0.030], b: [0.0, 0.090, -0.030], radius: 0.07}
  # m 17.789, I_min 0.128 -> r 0.120, I_mid 0.41 -> L 0.483 along the I_min axis through the CoM
  torso_link:
    - {a: [0.0, 0.003, 0.326], b: [0.001, 0.002, 0.083], radius: 0.12}
  # m 4.953, I_min 0.00678 -> r 0.052; bone to left_knee_joint origin
  left_hip_pitch_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.400], radius: 0.052}
  # m 2.824, I_min 0.00314 -> r 0.047; bone to left_ankle_joint origin
  left_knee_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.400], radius: 0.047}
  # r 0.03 from the URDF primitive; spans the URDF foot box (x -0.09..0.19), bottom on the sole z -0.062
  left_ankle_link:
    - {a: [-0.060, 0.0, -0.032], b: [0.160, 0.0, -0.032], radius: 0.03}
  # m 4.953, I_min 0.00678 -> r 0.052; bone to right_knee_joint origin
  right_hip_pitch_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.400], radius: 0.052}
  # m 2.824, I_min 0.00314 -> r 0.047; bone to right_ankle_joint origin
  right_knee_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.400], radius: 0.047}
  # r 0.03 from the URDF primitive; spans the URDF foot box (x -0.09..0.19), bottom on the sole z -0.062
  right_ankle_link:
    - {a: [-0.060, 0.0, -0.032], b: [0.160, 0.0, -0.032], radius: 0.03}
  # m 0.862, I_min 0.000623 -> r 0.038; bone to left_elbow_joint origin
  left_shoulder_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.018, 0.0, -0.198], radius: 0.038}
  # r 0.03 from the URDF primitive; the URDF forearm cylinder (r 0.03, to x 0.17)
  left_elbow_link:
    - {a: [0.0, 0.0, 0.0], b: [0.170, 0.0, 0.0], radius: 0.03}
  # m 0.862, I_min 0.000623 -> r 0.038; bone to right_elbow_joint origin
  right_shoulder_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.018, 0.0, -0.198], radius: 0.038}
  # r 0.03 from the URDF primitive; the URDF forearm cylinder (r 0.03, to x 0.17)
  right_elbow_link:
    - {a: [0.0, 0.0, 0.0], b: [0.170, 0.0, 0.0], radius: 0.03}

ignore_pairs:
  - [pelvis, torso_link]
  - [pelvis, left_hip_pitch_link]
  - [left_hip_pitch_link, left_knee_link]
  - [left_knee_link, left_ankle_link]
  - [pelvis, right_hip_pitch_link]
  - [right_hip_pitch_link, right_knee_link]
  - [right_knee_link, right_ankle_link]
  - [torso_link, left_shoulder_yaw_link]
  - [left_shoulder_yaw_link, left_elbow_link]
  - [torso_link, right_shoulder_yaw_link]
  - [right_shoulder_yaw_link, right_elbow_link]
