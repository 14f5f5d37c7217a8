stages: [load]
