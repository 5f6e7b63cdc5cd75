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
    nromal:
    - 0
    - 1
    - 0
