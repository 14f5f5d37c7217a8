# The retargeting evaluation of the demo corpus: the full method and its ablations
# (configs/variants/) on one corpus, compared in the paper's retargeting table
# (curation/eval/eval_runner.h). tools/variant-table makes the corpus and runs it:
#   ikeer eval configs/eval.yaml      # -> demo_out/eval/{eval.md, eval.json, report.html}
# Paths are relative to this file. `corpus` replaces each variant job's own corpus section.
name: demo_eval
corpus:
  format: beat2
  path: ../demo_out/corpus
variants:
  - variants/ik_only.yaml
  - variants/gradient_only.yaml
  - variants/ikeer_no_ee.yaml
  - variants/ikeer.yaml
output:
  dir: ../demo_out/eval
threads: 0
align_mode: paper
