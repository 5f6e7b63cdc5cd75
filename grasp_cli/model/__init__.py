"""The files a user writes: scenarios (``scenario``, with ``expr`` for the expressions in them and
``yaml_source`` for where each value stands), grasps files (``grasps_file``), the strict models
and located messages they share (``validation``), and what a scenario's numbers mean (``units``,
``motion`` for tasks given as a motion)."""
