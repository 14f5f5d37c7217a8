# Skeleton map: SMPL-X joint <- LAFAN1 (Ubisoft La Forge Animation dataset, Harvey et al. 2020)
# BVH skeleton: 22 joints, Hips, LeftUpLeg, LeftLeg, LeftFoot, LeftToe, RightUpLeg, ...,
# Spine, Spine1, Spine2, Neck, Head, LeftShoulder, LeftArm, LeftForeArm, LeftHand, ... (the
# names published with the dataset). Loaded by retarget::SkeletonMap.
#
# LAFAN1 is in centimetres and Y-up. Its rest pose is not a T-pose (the joints' zero rotations
# do not line up with SMPL-X's rest frames), so only positions correspond one to one;
# orientation targets need the per-joint rest offset of the keypoint map's calibration.
skeleton: lafan1
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: Spine
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: Spine1
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine2
  left_foot: LeftToe
  right_foot: RightToe
  neck: Neck
  left_collar: LeftShoulder
  right_collar: RightShoulder
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
