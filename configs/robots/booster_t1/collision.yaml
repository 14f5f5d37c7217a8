# Self-collision capsules of the Booster T1 (29 DoF), for the robot_attributes filter.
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
  # r 0.085 from the URDF primitive; inside the URDF trunk box (0.17 x 0.18 x 0.29 at (0.06, 0, 0.12)): its z axis, r = half its depth
  Trunk:
    - {a: [0.060, 0.0, 0.060], b: [0.060, 0.0, 0.180], radius: 0.085}
  # r 0.08 from the URDF primitive; the URDF head sphere
  H2:
    - {a: [0.010, 0.0, 0.110], b: [0.010, 0.0, 0.110], radius: 0.08}
  # r 0.06 from the URDF primitive; the URDF waist cylinder (r 0.06, length 0.1 along y) as a sphere
  Waist:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, 0.0], radius: 0.06}
  # r 0.035 from the URDF primitive; encloses the URDF shoulder cylinder (r 0.03, length 0.07 along x at y 0.047)
  AL1:
    - {a: [0.0, 0.047, 0.0], b: [0.0, 0.047, 0.0], radius: 0.035}
  # r 0.03 from the URDF primitive; bone to Left_Elbow_Yaw origin
  AL3:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.147, 0.0], radius: 0.03}
  # r 0.035 from the URDF primitive; bone to Left_Wrist_Pitch origin
  AL4:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.105, 0.0], radius: 0.035}
  # r 0.06 from the URDF primitive; the URDF hand cylinder (r 0.06, length 0.15 along y at y 0.1)
  left_hand_link:
    - {a: [0.0, 0.085, 0.0], b: [0.0, 0.115, 0.0], radius: 0.06}
  # r 0.035 from the URDF primitive; encloses the URDF shoulder cylinder
  AR1:
    - {a: [0.0, -0.047, 0.0], b: [0.0, -0.047, 0.0], radius: 0.035}
  # r 0.03 from the URDF primitive; bone to Right_Elbow_Yaw origin
  AR3:
    - {a: [0.0, 0.0, 0.0], b: [0.0, -0.147, 0.0], radius: 0.03}
  # r 0.035 from the URDF primitive; bone to Right_Wrist_Pitch origin
  AR4:
    - {a: [0.0, 0.0, 0.0], b: [0.0, -0.105, 0.0], radius: 0.035}
  # r 0.06 from the URDF primitive; the URDF hand cylinder
  right_hand_link:
    - {a: [0.0, -0.085, 0.0], b: [0.0, -0.115, 0.0], radius: 0.06}
  # r 0.045 from the URDF primitive; the URDF hip cylinder (r 0.045, length 0.085) as a sphere
  Hip_Pitch_Left:
    - {a: [-0.002, 0.0, -0.020], b: [-0.002, 0.0, -0.020], radius: 0.045}
  # r 0.05 from the URDF primitive; bone to Left_Knee_Pitch origin
  Hip_Yaw_Left:
    - {a: [0.0, 0.0, 0.0], b: [-0.014, 0.0, -0.134], radius: 0.05}
  # r 0.045 from the URDF primitive; bone to Left_Ankle_Pitch origin
  Shank_Left:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.280], radius: 0.045}
  # r 0.022 from the URDF primitive; spans the URDF foot box (x -0.102..0.123, z -0.0432..0.0004): its bottom is the sole
  left_foot_link:
    - {a: [-0.080, 0.0, -0.021], b: [0.101, 0.0, -0.021], radius: 0.022}
  # r 0.045 from the URDF primitive; the URDF hip cylinder as a sphere
  Hip_Pitch_Right:
    - {a: [-0.002, 0.0, -0.020], b: [-0.002, 0.0, -0.020], radius: 0.045}
  # r 0.05 from the URDF primitive; bone to Right_Knee_Pitch origin
  Hip_Yaw_Right:
    - {a: [0.0, 0.0, 0.0], b: [-0.014, 0.0, -0.134], radius: 0.05}
  # r 0.045 from the URDF primitive; bone to Right_Ankle_Pitch origin
  Shank_Right:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.280], radius: 0.045}
  # r 0.022 from the URDF primitive; spans the URDF foot box: its bottom is the sole
  right_foot_link:
    - {a: [-0.080, 0.0, -0.021], b: [0.101, 0.0, -0.021], radius: 0.022}

ignore_pairs:
  - [Trunk, H2]
  - [Trunk, Waist]
  - [Trunk, AL1]
  - [AL1, AL3]
  - [AL3, AL4]
  - [AL4, left_hand_link]
  - [Trunk, AR1]
  - [AR1, AR3]
  - [AR3, AR4]
  - [AR4, right_hand_link]
  - [Waist, Hip_Pitch_Left]
  - [Hip_Pitch_Left, Hip_Yaw_Left]
  - [Hip_Yaw_Left, Shank_Left]
  - [Shank_Left, left_foot_link]
  - [Waist, Hip_Pitch_Right]
  - [Hip_Pitch_Right, Hip_Yaw_Right]
  - [Hip_Yaw_Right, Shank_Right]
  - [Shank_Right, right_foot_link]
