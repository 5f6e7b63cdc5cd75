grasps:
- id: 1
  contacts: []
