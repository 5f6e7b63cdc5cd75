template: no_such_template.yaml
objects: {files: meshes/cube.stl}
