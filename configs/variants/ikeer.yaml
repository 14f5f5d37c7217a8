# Variant `ikeer`: the full method (method.md) — IK initialisation, then the refinement with
# keypoint tracking, the energy envelope (L_EE = 1 − NCC) and the physical losses.
#   ikeer run configs/variants/ikeer.yaml          # -> demo_out/ikeer
name: ikeer
corpus:
  format: beat2
  path: ../../demo_out/corpus
robot: ../robots/unitree_g1_29dof/robot.yaml
stages:
  - stage: load
  - stage: human_fk
  - stage: retarget_targets
  - stage: ik_init
  - stage: ikeer_refine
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
  - stage: retarget_metrics
output:
  dir: ../../demo_out/ikeer
