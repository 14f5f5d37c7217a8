name: a
corpus: &c {format: beat2, path: x, splits: [train, val]}
stages:
  - &s {stage: load}
  - stage: human_fk
    params: {hands: false}
output: {dir: out, shard_max_mb: 0.5, write_audio: false}
extra: *c
