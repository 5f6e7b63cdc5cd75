grasps:
- id: 1
