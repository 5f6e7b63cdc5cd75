# a re-centred grasp's shift is a vector of three lengths in the object frame: two are given
grasps:
  - id: pads
    shift: [1.5, 0]
    contacts:
      - {point: [0, 0, 20], normal: [0, 0, -1], body: f1}
      - {point: [0, 0, -20], normal: [0, 0, 1], body: f2}
