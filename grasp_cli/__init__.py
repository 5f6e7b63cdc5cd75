"""grasp: task-oriented grasp planning for robot hands on objects made of convex parts."""

__version__ = "0.1.0"
