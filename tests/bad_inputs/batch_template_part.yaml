# placements on a named part cannot apply to every object
template: ../../scenarios/bulb.yaml
objects: {files: meshes/cube.stl}
