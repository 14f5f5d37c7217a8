# Self-collision capsules of the Unitree G1 (29 DoF, rev 1.0), for the robot_attributes filter.
# Loaded by filters::CollisionModel (filters/collision_model.h documents the format); robot.yaml
# points here with `collision: collision.yaml`.
#
# Each capsule is a segment a-b in its link's frame (metres, the URDF link frame) swept by a
# sphere of `radius`. Unitree's collision geometry is meshes (not shipped), so the figures are
# derived from what the URDF / MJCF publish (g1_29dof_rev_1_0, see NOTICE):
#  - Bone segments: from the link's origin (its joint) to the next joint origin down the chain
#    (URDF <joint><origin xyz>), so a limb capsule ends on the axes it turns about.
#  - Radii ("inertia-equivalent"): the radius of the uniform solid cylinder with the link's URDF
#    mass m and smallest principal moment of inertia I_min about its CoM, r = sqrt(2 I_min / m),
#    rounded to the mm. Where a link has no bone (torso, head, hand, foot) the capsule lies along
#    the principal axis of I_min through the URDF CoM and is as long overall as that cylinder,
#    L = sqrt(12 I_mid / m - 3 r^2), i.e. its segment is L - 2r long.
#  - Primitives: where the URDF / MJCF carry a collision primitive (the shoulder cylinders, the
#    four sole spheres) the capsule encloses it (segment = the cylinder's axis, same radius) or
#    spans it (the foot).
# Links without a capsule (hip_pitch, ankle_pitch, waist_yaw/roll, wrist_roll and the frames
# without mass) are small motor housings inside the neighbouring capsules' end caps.
# Links that ride on one rigid body (torso_link + head_link, wrist_yaw_link + rubber_hand) are
# never paired: fixed joints cannot bring them closer.
capsules:
  # I_min 7.92e-3 kg m^2, m 3.813 kg -> r 0.064; the segment spans the hip joints
  # (y = +-0.064452) at the URDF CoM height z = -0.07605.
  pelvis:
    - {a: [0.0, -0.064, -0.076], b: [0.0, 0.064, -0.076], radius: 0.064}
  # m 6.78, I_min 2.5652e-2 (about z) -> r 0.087, I_mid 4.7014e-2 -> L 0.246; CoM
  # (0.000931, 0.000346, 0.15082): segment z 0.151 +- (0.123 - 0.087).
  torso_link:
    - {a: [0.001, 0.0, 0.115], b: [0.001, 0.0, 0.187], radius: 0.087}
  # m 1.036, I_min 1.808e-3 (about z) -> r 0.059, I_mid 4.085e-3 -> L 0.192; CoM
  # (0.005267, 0.000299, 0.449869): segment z 0.450 +- (0.096 - 0.059).
  head_link:
    - {a: [0.005, 0.0, 0.413], b: [0.005, 0.0, 0.487], radius: 0.059}

  # Legs. Bones: hip_roll -> hip_yaw joint (0.025001, 0, -0.12412); hip_yaw (thigh) -> knee
  # joint (-0.078273, +-0.0021489, -0.17734); knee (shank) -> ankle_pitch joint
  # (0, -+9.4445e-05, -0.30001). Radii: I_min/m 1.49e-3/1.52 -> 0.044, 1.60e-3/1.702 -> 0.043,
  # 1.46e-3/1.932 -> 0.039.
  left_hip_roll_link:
    - {a: [0.0, 0.0, 0.0], b: [0.025, 0.0, -0.124], radius: 0.044}
  left_hip_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [-0.078, 0.002, -0.177], radius: 0.043}
  left_knee_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.300], radius: 0.039}
  # Foot: radius 0.027 (I_min 2.18e-4 about x, m 0.608); the capsule spans the sole spheres
  # (MJCF/URDF ankle_roll_link spheres at x = -0.05 and 0.12, bottom z = -0.035) end to end and
  # its bottom is the sole: segment x in [-0.05 + r, 0.12 - r] at z = -0.035 + r.
  left_ankle_roll_link:
    - {a: [-0.023, 0.0, -0.008], b: [0.093, 0.0, -0.008], radius: 0.027}
  right_hip_roll_link:
    - {a: [0.0, 0.0, 0.0], b: [0.025, 0.0, -0.124], radius: 0.044}
  right_hip_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [-0.078, -0.002, -0.177], radius: 0.043}
  right_knee_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0, 0.0, -0.300], radius: 0.039}
  right_ankle_roll_link:
    - {a: [-0.023, 0.0, -0.008], b: [0.093, 0.0, -0.008], radius: 0.027}

  # Arms. Shoulder pitch / roll: the URDF & MJCF collision cylinders, enclosed (pitch: r 0.03,
  # length 0.05 along x at (0, +-0.04, -0.01); roll: r 0.03, length 0.03 along z at
  # (-0.004, +-0.006, -0.053)). Bones: shoulder_yaw (upper arm) -> elbow joint
  # (0.015783, 0, -0.080518); elbow (forearm) -> wrist_roll joint (0.1, +-0.00188791, -0.01);
  # wrist_pitch -> wrist_yaw joint (0.046, 0, 0); wrist_yaw -> palm (0.0415, +-0.003, 0).
  # Radii: I_min/m 4.01e-4/0.734 -> 0.033, 2.59e-4/0.600 -> 0.029, 1.65e-4/0.484 -> 0.026,
  # 3.76e-5/0.0846 -> 0.030. Hand: m 0.17, I_min 9.40e-5 (about ~x) -> r 0.033, L 0.110; CoM
  # (0.0536, -+0.0030, 0.0022): segment x 0.054 +- (0.055 - 0.033).
  left_shoulder_pitch_link:
    - {a: [-0.025, 0.04, -0.01], b: [0.025, 0.04, -0.01], radius: 0.03}
  left_shoulder_roll_link:
    - {a: [-0.004, 0.006, -0.038], b: [-0.004, 0.006, -0.068], radius: 0.03}
  left_shoulder_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.016, 0.0, -0.081], radius: 0.033}
  left_elbow_link:
    - {a: [0.0, 0.0, 0.0], b: [0.100, 0.002, -0.010], radius: 0.029}
  left_wrist_pitch_link:
    - {a: [0.0, 0.0, 0.0], b: [0.046, 0.0, 0.0], radius: 0.026}
  left_wrist_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0415, 0.003, 0.0], radius: 0.030}
  left_rubber_hand:
    - {a: [0.032, -0.003, 0.002], b: [0.076, -0.003, 0.002], radius: 0.033}
  right_shoulder_pitch_link:
    - {a: [-0.025, -0.04, -0.01], b: [0.025, -0.04, -0.01], radius: 0.03}
  right_shoulder_roll_link:
    - {a: [-0.004, -0.006, -0.038], b: [-0.004, -0.006, -0.068], radius: 0.03}
  right_shoulder_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.016, 0.0, -0.081], radius: 0.033}
  right_elbow_link:
    - {a: [0.0, 0.0, 0.0], b: [0.100, -0.002, -0.010], radius: 0.029}
  right_wrist_pitch_link:
    - {a: [0.0, 0.0, 0.0], b: [0.046, 0.0, 0.0], radius: 0.026}
  right_wrist_yaw_link:
    - {a: [0.0, 0.0, 0.0], b: [0.0415, -0.003, 0.0], radius: 0.030}
  right_rubber_hand:
    - {a: [0.032, 0.003, 0.002], b: [0.076, 0.003, 0.002], radius: 0.033}

# Never checked. Adjacent: neighbours along the kinematic chain once the links without capsules
# are skipped (they meet at a joint, so their capsules overlap there by construction).
ignore_pairs:
  - [pelvis, torso_link]                  # via waist_yaw / waist_roll
  - [pelvis, left_hip_roll_link]          # via left_hip_pitch
  - [left_hip_roll_link, left_hip_yaw_link]
  - [left_hip_yaw_link, left_knee_link]
  - [left_knee_link, left_ankle_roll_link]  # via left_ankle_pitch
  - [pelvis, right_hip_roll_link]
  - [right_hip_roll_link, right_hip_yaw_link]
  - [right_hip_yaw_link, right_knee_link]
  - [right_knee_link, right_ankle_roll_link]
  - [torso_link, left_shoulder_pitch_link]
  - [left_shoulder_pitch_link, left_shoulder_roll_link]
  - [left_shoulder_roll_link, left_shoulder_yaw_link]
  - [left_shoulder_yaw_link, left_elbow_link]
  - [left_elbow_link, left_wrist_pitch_link]  # via left_wrist_roll
  - [left_wrist_pitch_link, left_wrist_yaw_link]
  - [left_wrist_pitch_link, left_rubber_hand]  # the hand rides on the wrist_yaw body
  - [torso_link, right_shoulder_pitch_link]
  - [right_shoulder_pitch_link, right_shoulder_roll_link]
  - [right_shoulder_roll_link, right_shoulder_yaw_link]
  - [right_shoulder_yaw_link, right_elbow_link]
  - [right_elbow_link, right_wrist_pitch_link]
  - [right_wrist_pitch_link, right_wrist_yaw_link]
  - [right_wrist_pitch_link, right_rubber_hand]
