template: ../../scenarios/gripper.yaml
objects:
  files: meshes/cube.stl
  scale: -2
