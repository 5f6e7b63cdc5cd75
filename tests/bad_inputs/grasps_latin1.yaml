# grasps, saved as Latin-1 (café)
grasps: []
