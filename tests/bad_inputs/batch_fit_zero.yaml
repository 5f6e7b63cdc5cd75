template: ../../scenarios/gripper.yaml
objects:
  files: meshes/cube.stl
  scale: {fit: 0}
