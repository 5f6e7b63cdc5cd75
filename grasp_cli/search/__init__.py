"""Finding the grasps a hand can make: the palm's placements (``placement``), contacts settled on
a mesh's own triangles (``settle``) and the search over placements and finger joints
(``feasible``, the paper's Algorithm 1)."""
