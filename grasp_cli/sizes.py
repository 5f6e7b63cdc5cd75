"""How work is cut into pieces: the batch sizes and the thresholds for going parallel, in one
place. None of them changes a result (the reports do not depend on them, nor on the number of
processes); they trade memory against speed. Modules read them at call time (``sizes.NAME``), so
a test may change one."""

from __future__ import annotations

# the search (search/feasible.py)
#: placements processed together (bounds memory: chunk × joint samples × 3 floats per finger)
SEARCH_CHUNK = 256
#: a refinement round's placements (search.refine) go in this many chunks, of at least
#: REFINE_CHUNK_MIN placements (at most SEARCH_CHUNK); a round of two chunks or more runs on
#: every core (its fingers touch, so a placement costs 2-10 times a grid one: 50-300 ms on one
#: core, well above a fork)
REFINE_CHUNKS = 8
REFINE_CHUNK_MIN = 16
#: the up-front estimate of a plan's work (planning/budget.py) counts a refined placement as
#: this many of the grid's (measured 2-10: the Allegro on a scanned can 54 ms against 27 ms on
#: one core; the SCHUNK SVH on the YCB drill about 160 ms against 30 ms)
REFINE_COST = 4
#: below this many grid evaluations (placements × fingers × joint samples × object parts) the
#: search stays in one process
PARALLEL_SEARCH = 2_000_000

# the LPs (quality/sigma.py, planning/planner.py)
#: LPs of one shape pivoted together (the memory of a batch grows with it times the samples)
LP_BATCH = 256
#: below this many LP right-hand sides (grasps × samples over all tasks) one process is faster
PARALLEL_THRESHOLD = 50_000
#: grasps per unit of work handed to a worker process when every grasp is scored
SCORE_UNIT = 256

# the pruned optimum (quality/optimal.py, planning/planner.py)
#: grasps searched together for an optimum with pruning (each unit keeps its own incumbent)
PRUNE_UNIT = 1024
#: grasps whose bounds at the newest incumbents' peaks are found together: the first batch and
#: the largest (each batch doubles)
PRUNE_FIRST = 4
PRUNE_BATCH = 256

# robust qualities (planning/robustness.py)
#: grasps given to a worker process at a time (their perturbed poses closed together)
ROBUST_UNIT = 64
#: grasps per task whose robust quality the pruned search takes in its first round (the count
#: doubles every round)
ROBUST_PRUNE_ROUND = 4

# chunked array computations (arrays.py)
#: the most elements a temporary (rows × width) array may hold in a chunked computation (32 MiB
#: of float64): a query over many points and many facets is split into row blocks below this
CHUNK_ELEMENTS = 4 * 2**20
