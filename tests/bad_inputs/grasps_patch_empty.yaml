# a patch needs at least one vertex
grasps:
  - id: pads
    contacts:
      - {point: [0, 0, 20], normal: [0, 0, -1], body: f1, patch: []}
      - {point: [0, 0, -20], normal: [0, 0, 1], body: f2}
