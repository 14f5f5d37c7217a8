corpus: {path: x}
stages: [load]
output: out

#--set
output.shard_max_mb=1
