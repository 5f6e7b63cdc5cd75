# the template is itself a bad scenario: its error is reported in it, with its line
template: templates/gripper_mu_negative.yaml
objects: {files: meshes/cube.stl}
