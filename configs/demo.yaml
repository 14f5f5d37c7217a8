# The demo job: the built-in demo corpus (tools/demo makes it with `ikeer make-demo-corpus`)
# curated for the Unitree G1. Paths are relative to this file; --set overrides any key.
#   ikeer run configs/demo.yaml                        # -> demo_out/run
#   ikeer run configs/demo.yaml --threads 1 --out /tmp/x
name: demo
corpus:
  format: beat2
  path: ../demo_out/corpus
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
  dir: ../demo_out/run
  shard_max_mb: 64
