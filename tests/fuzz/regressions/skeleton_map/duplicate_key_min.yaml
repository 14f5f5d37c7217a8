skeleton: x
joints:
  pelvis: A
  pelvis: B
