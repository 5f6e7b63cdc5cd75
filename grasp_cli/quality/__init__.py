"""How well a grasp holds a task: contacts and their friction, the σ_min programs (the LP with
basis reuse, the cone program), a task's quality, the optimum, the classic metrics.

``friction`` and ``contacts`` hold the contact models and the wrench matrices; ``sigma`` the LP
(HiGHS and the batched ``dual_simplex``), ``conic`` the second-order cone program, ``programs``
which of them a grasp gets; ``task`` a task's quality, ``scoring`` saved grasps scored,
``optimal`` the optimum (exhaustive or pruned), ``metrics`` the classic metrics. Siblings import
each other by module; the names below are the package's face.
"""

from grasp_cli.quality.dual_simplex import INFEASIBLE
from grasp_cli.quality.programs import Program, SolverCounts, program_for, programs_for
from grasp_cli.quality.sigma import SigmaProgram, constraint_matrix, lp_sigmas
from grasp_cli.quality.task import (
    TaskQuality,
    TaskSamples,
    sigmas_of,
    task_qualities,
    task_quality,
    unbalanced_reason,
)

__all__ = [
    "INFEASIBLE",
    "Program",
    "SigmaProgram",
    "SolverCounts",
    "TaskQuality",
    "TaskSamples",
    "constraint_matrix",
    "lp_sigmas",
    "program_for",
    "programs_for",
    "sigmas_of",
    "task_qualities",
    "task_quality",
    "unbalanced_reason",
]
