grasps:
- id: 1
  contacts:
  - point:
    - 0
    - 20
    - 0
    normal:
    - 0
    - -1
    - 0
    mu: -1
