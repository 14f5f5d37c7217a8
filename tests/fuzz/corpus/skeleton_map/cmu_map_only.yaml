# Skeleton map: SMPL-X joint <- CMU motion-capture skeleton, as in the "cgspeed" BVH conversion
# of the CMU Graphics Lab database (B. Hahne, 2008; 31 joints, Y up). Loaded by
# retarget::SkeletonMap (retarget/skeleton_map.h documents the format).
#
# Checked against the real clips 01_01.bvh / 01_03.bvh: the joint whose ORIGIN sits where the
# SMPL-X joint does is chosen, so positions correspond:
#   LHipJoint / RHipJoint have zero offset (they sit on Hips): the hip centres are the origins
#   of LeftUpLeg / RightUpLeg. LeftToeBase's origin is the ball of the foot (SMPL-X left_foot).
#   The spine: LowerBack sits on Hips, Spine ~11 cm and Spine1 ~23 cm above; Spine1 carries the
#   shoulders and neck, so it is the chest (spine3, whose orientation drives the torso). Neck
#   has zero offset from Spine1; Neck1's origin is the base of the neck (SMPL-X neck).
#   LeftShoulder (zero offset from Spine1) is the collar; LeftArm the shoulder joint.
# Not mapped: the finger stubs (LeftFingerBase, LFingers, LThumb): CMU has no finger joints
# that match SMPL-X's.
skeleton: cmu
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: LowerBack
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: Spine
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine1
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck1
  left_collar: LeftShoulder
  right_collar: RightShoulder
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
