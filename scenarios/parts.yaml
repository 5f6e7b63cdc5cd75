# yaml-language-server: $schema=../schemas/batch.schema.json
#
# A batch (grasp batch scenarios/parts.yaml): the parallel-jaw gripper of gripper.yaml, with its
# tasks (lift, stir), on every mesh below parts/ — a box, a cylinder, two random convex blobs, a
# union of boxes and a solid of revolution with a waist, made by benchmarks/objects.py. Each mesh
# is scaled so that its largest extent is 60 mm, centred on its bounding box and split into convex
# pieces by CoACD (cached in parts/*/.grasp-cache). Results go to grasp-out/parts/<object>/ and
# grasp-out/parts/summary.csv.
template: gripper.yaml          # its object (the mug) is replaced by each mesh in turn
objects:
  files: "parts/**/*.stl"
  scale: {fit: 0.06}            # m, as the template's units
  origin: center
  convex: decompose
  decomposition: {threshold: 0.08, max_hulls: 16, max_vertices: 32}
