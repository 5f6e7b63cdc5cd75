"""Grasps handed to robot stacks and peers: DexGraspBench's grasp files and MoveIt's ``Grasp``
messages, from a plan made in a scene (its postures)."""
