# The demo job for the Unitree H1 (19 DoF): configs/demo.yaml (the full method, both filters,
# trimming) with the robot and its keypoint map swapped - a robot is configuration only
# (README "Adding a robot"). Paths are relative to this file; --set overrides any key.
#   ikeer run configs/demo_h1.yaml                   # -> demo_out/run_h1
name: demo_h1
corpus:
  format: beat2
  path: ../demo_out/corpus
robot: robots/unitree_h1/robot.yaml
# How the human maps onto the robot, for every stage (keypoint map; human foot-contact rule).
retarget: {keypoint_map: keypoint_maps/h1_smplx.yaml}
stages:
  - stage: load
  - stage: human_plausibility
  - stage: human_fk
  - stage: retarget_targets
  - stage: ik_init
  - stage: ikeer_refine
  - stage: robot_attributes   # reach: the map's keypoints tracking the human wrists (left_hand, right_hand)
  - stage: retarget_metrics
trim: {policy: trim, min_piece_s: 4.0, margin_s: 0.5}
output:
  dir: ../demo_out/run_h1
  shard_max_mb: 64
  gmr_export: true
