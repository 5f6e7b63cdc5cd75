template: ../../scenarios/gripper.yaml
objects: {files: "meshes/**/*.nothing"}
