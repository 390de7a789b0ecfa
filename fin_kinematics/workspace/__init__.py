"""The fin's workspace (issue 5): batched sweeps in servo and task space.

Everything is SI (rad, m); reports and CSV columns are in degrees and mm. The sweeps close every
point's loop with a batched Newton-Raphson whose residual and Jacobian come from the joint
placements and axes of the Pinocchio model (:mod:`.batch`); tests hold them equal to Pinocchio's
constraint and to :meth:`Fin.solve`.
"""

from .batch import BatchClosure, BatchSolution, Chain
from .sweep import (CLOSURE, Sweep, servo_angles_array, servo_sweep, solve_points, task_points,
                    task_sweep)

__all__ = [
    "BatchClosure", "BatchSolution", "CLOSURE", "Chain", "Sweep", "servo_angles_array",
    "servo_sweep", "solve_points", "task_points", "task_sweep",
]
