# Ablation variant `gradient_only`: the refinement alone, started from the zero pose (no IK
# initialisation), with keypoint tracking and the physical losses but no energy envelope. Shows
# what the IK initialisation buys.
#   ikeer run configs/variants/gradient_only.yaml  # -> demo_out/gradient_only
name: gradient_only
corpus:
  format: beat2
  path: ../../demo_out/corpus
robot: ../robots/unitree_g1_29dof/robot.yaml
stages:
  - stage: load
  - stage: human_fk
  - stage: retarget_targets
  - stage: ikeer_refine
    needs: [retarget_targets]
    params:
      init: neutral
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
  dir: ../../demo_out/gradient_only
