# A folder of CMU motion-capture BVH files (the "cgspeed" conversion: 31 joints, Y up, 120 Hz)
# -> Unitree G1. Point it at your own copy:
#   ikeer run configs/bvh_cmu_g1.yaml --set corpus.path=/data/cmu_bvh --out /data/g1_cmu
# Files are read recursively (ids from relative paths); a WAV beside a .bvh with the same stem is
# its audio, else the sequence has none: the energy-envelope loss is skipped for it and Align/NCC
# are NaN (README "Corpora").
name: bvh_cmu_g1
corpus:
  format: bvh
  path: /data/cmu_bvh
  # Which CMU joint stands for which SMPL-X joint.
  skeleton_map: skeleton_maps/cmu.yaml
  # cgspeed's unit: the ASF length unit, 1/0.45 inch.
  unit_m: 0.056444
  # The method runs at BEAT2's rate; 120 Hz mocap is resampled on load (slerp / lerp).
  fps: 30
robot: robots/unitree_g1_29dof/robot.yaml
retarget: {keypoint_map: keypoint_maps/g1_smplx.yaml}
stages:
  - stage: load
  - stage: human_plausibility
    params:
      # Mocap without speech: the audio checks are not applicable.
      require_audio: false
      # Raw optical mocap is not MoSh-smoothed like AMASS (PHUMA's 50 m/s^3 is for AMASS): on
      # the two CMU clips of ../shared, marker jitter alone gives a median root jerk of 85 and
      # 145 m/s^3 at 30 fps, and their jumps more. 300 still catches a glitch (a 5 cm pelvis
      # jump in one frame is ~4000 m/s^3 over its window).
      max_root_jerk_mps3: 300
  - stage: human_fk
  - stage: retarget_targets
  - stage: ik_init
  - stage: ikeer_refine
    params:
      # Whole-body mocap swings its arms past the hips (jumps, walks): the hand must go around
      # the G1's wide hips, and 2 iterations per outer iteration (the default, enough for
      # co-speech gestures) leave it 1-3 cm inside on the CMU clips; 3 keep it under 1 cm.
      iterations: 3
      losses:
        - {loss: keypoints, weight: 1}
        - {loss: energy_envelope, weight: 0.01}
        - {loss: joint_limits, weight: 100}
        - {loss: joint_velocity, weight: 1}
        - {loss: foot_contact, weight: 3000}
        - {loss: skating, weight: 100}
        - {loss: smoothness, weight: 1e-4}
        - {loss: self_collision, weight: 3000}
  - stage: robot_attributes
  - stage: retarget_metrics
# A local defect (a jump too high, a glitch) costs only the frames around it: the clean pieces of
# at least 4 s are kept as <id>_partNN samples.
trim: {policy: trim, min_piece_s: 4.0, margin_s: 0.5}
output:
  dir: /data/ikeer/bvh_cmu_g1
  shard_max_mb: 512
run:
  threads: 0
