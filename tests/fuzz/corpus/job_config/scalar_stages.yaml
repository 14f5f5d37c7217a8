corpus: {path: x}
stages: [load, human_fk]
run: {threads: 1}
