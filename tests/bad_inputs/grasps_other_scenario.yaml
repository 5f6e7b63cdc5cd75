scenario:
  fingerprint: '0000000000000000000000000000000000000000000000000000000000000000'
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
