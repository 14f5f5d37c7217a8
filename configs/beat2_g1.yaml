# A real BEAT2 English folder -> Unitree G1. Point it at your own copy of the corpus (ikeer never
# downloads it):
#   ikeer run configs/beat2_g1.yaml --set corpus.path=/data/beat_english_v2.0.0 --out /data/g1
# Optionally the SMPL-X 2020 body model for exact per-subject skeletons (not redistributable;
# download it yourself): --set human.body_model=/models/SMPLX_NEUTRAL_2020.npz
name: beat2_g1
corpus:
  format: beat2
  path: /data/beat_english_v2.0.0
  splits: [train, val, test]
robot: robots/unitree_g1_29dof/robot.yaml
# How the human maps onto the robot, for every stage (keypoint map; human foot-contact rule).
retarget: {keypoint_map: keypoint_maps/g1_smplx.yaml}
stages:
  - stage: load
  - stage: human_plausibility
  - stage: human_fk
  - stage: retarget_targets
  - stage: ik_init
  - stage: ikeer_refine
    # The default objective (ikeer stages lists it) plus self_collision, which needs the robot's
    # collision capsules (robot.yaml `collision`).
    params:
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
# A local defect (a second of floating, a glitch) costs only the frames around it: the clean
# pieces of at least 4 s are kept as <id>_partNN samples.
trim: {policy: trim, min_piece_s: 4.0, margin_s: 0.5}
output:
  dir: /data/ikeer/beat2_g1
  shard_max_mb: 512
run:
  threads: 0
