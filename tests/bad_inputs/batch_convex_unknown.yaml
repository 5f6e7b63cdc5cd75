template: ../../scenarios/gripper.yaml
objects: {files: meshes/cube.stl, convex: voxels}
