# Ablation variant `ikeer_no_ee`: the full method without the energy-envelope loss, everything
# else as in ikeer.yaml. The difference to `ikeer` is what the audio alignment term buys.
#   ikeer run configs/variants/ikeer_no_ee.yaml    # -> demo_out/ikeer_no_ee
name: ikeer_no_ee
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
        - {loss: joint_limits, weight: 100}
        - {loss: joint_velocity, weight: 1}
        - {loss: foot_contact, weight: 3000}
        - {loss: skating, weight: 100}
        - {loss: smoothness, weight: 1e-4}
        - {loss: self_collision, weight: 3000}
  - stage: retarget_metrics
output:
  dir: ../../demo_out/ikeer_no_ee
