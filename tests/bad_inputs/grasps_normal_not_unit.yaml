grasps:
- id: 1
  contacts:
  - point:
    - 0
    - 20
    - 0
    normal:
    - 0
    - -2
    - 0
