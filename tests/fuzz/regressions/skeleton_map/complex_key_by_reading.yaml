skeleton: x
joints:
  ? [a, b]
  : Hips
