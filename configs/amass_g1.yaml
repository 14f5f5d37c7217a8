# An AMASS folder tree (SMPL-X or SMPL+H .npz fits, Z-up, 30-120 Hz) -> Unitree G1. Point it at
# your own copy (ikeer never downloads it):
#   ikeer run configs/amass_g1.yaml --set corpus.path=/data/amass --out /data/g1_amass
# Files are read recursively (ids from relative paths; shape.npz files are skipped); a WAV beside
# an .npz with the same stem is its audio, else the sequence has none: the energy-envelope loss
# is skipped for it and Align/NCC are NaN (README "Corpora").
name: amass_g1
corpus:
  format: amass
  path: /data/amass
  # The method runs at BEAT2's rate; AMASS's 60-120 Hz are resampled on load (slerp / lerp).
  fps: 30
robot: robots/unitree_g1_29dof/robot.yaml
retarget: {keypoint_map: keypoint_maps/g1_smplx.yaml}
stages:
  - stage: load
  - stage: human_plausibility
    params:
      # Mocap without speech: the audio checks are not applicable.
      require_audio: false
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
  dir: /data/ikeer/amass_g1
  shard_max_mb: 512
run:
  threads: 0
