# a patch is flat: its last vertex stands 2 mm above the contact's plane
grasps:
  - id: pads
    contacts:
      - {point: [0, 0, 20], normal: [0, 0, -1], body: f1,
         patch: [[5, 5, 20], [-5, 5, 20], [-5, -5, 20], [5, -5, 22]]}
      - {point: [0, 0, -20], normal: [0, 0, 1], body: f2}
