"""A plan from a scenario: the problem as arrays (``problem``), its cost estimated up front
(``budget``), the hand's pose errors (``perturbations``) and the grasps re-formed under them
(``robustness``), and the whole plan (``planner``): search, qualities, optima."""
