# a patch takes a friction pyramid: the exact cone is for point contacts
grasps:
  - id: pads
    contacts:
      - {point: [0, 0, 20], normal: [0, 0, -1], body: f1, edges: exact,
         patch: [[5, 5, 20], [-5, 5, 20], [-5, -5, 20], [5, -5, 20]]}
      - {point: [0, 0, -20], normal: [0, 0, 1], body: f2}
