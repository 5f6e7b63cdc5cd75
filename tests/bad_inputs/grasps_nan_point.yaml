grasps:
  - id: 1
    contacts:
      - {point: [.nan, 0, 0], normal: [1, 0, 0]}
