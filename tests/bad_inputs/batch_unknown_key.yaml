template: ../../scenarios/gripper.yaml
objects: {files: meshes/cube.stl, scael: 2}
