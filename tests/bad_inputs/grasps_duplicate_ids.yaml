grasps:
- id: 1
  contacts:
  - &id001
    point:
    - 0
    - 20
    - 0
    normal:
    - 0
    - -1
    - 0
- id: 1
  contacts:
  - *id001
