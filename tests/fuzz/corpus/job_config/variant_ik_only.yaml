# Ablation variant `ik_only` (method.md): the per-frame IK initialisation alone, no refinement.
# The baseline the refinement variants are compared against on the demo corpus:
#   ikeer run configs/variants/ik_only.yaml        # -> demo_out/ik_only
name: ik_only
corpus:
  format: beat2
  path: ../../demo_out/corpus
robot: ../robots/unitree_g1_29dof/robot.yaml
stages:
  - stage: load
  - stage: human_fk
  - stage: retarget_targets
  - stage: ik_init
  - stage: retarget_metrics
output:
  dir: ../../demo_out/ik_only
