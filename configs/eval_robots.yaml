# The demo corpus retargeted to three humanoids by the full method: one `ikeer eval` table with
# a row per robot (the G1's configs/demo.yaml, the H1's demo_h1.yaml, the T1's demo_t1.yaml).
#   ikeer make-demo-corpus --out demo_out/corpus_clean --defect-fraction 0
#   ikeer eval configs/eval_robots.yaml   # -> demo_out/eval_robots/{eval.md, eval.json, report.html}
# The corpus is the demo corpus without injected defects: the jobs trim, and `ikeer eval` decodes
# each kept sequence whole for the human rows, which a sequence with NaN frames cannot be.
# Rows are scored on the sequences every robot kept. Each robot's Align and diversity use the
# links its keypoint map declares (metrics.align); the human rows use the first variant's
# (the G1's) joints. Paths are relative to this file.
name: demo_robots
corpus:
  format: beat2
  path: ../demo_out/corpus_clean
variants:
  - {job: demo.yaml, label: unitree_g1_29dof}
  - {job: demo_h1.yaml, label: unitree_h1}
  - {job: demo_t1.yaml, label: booster_t1}
output:
  dir: ../demo_out/eval_robots
threads: 0
align_mode: paper
