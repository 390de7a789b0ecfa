"""A small problem with a known optimum, for checking the search machinery.

:class:`KnownFront`: two variables x, y in [0, 1], objectives f1 = x and
f2 = (1 + 10 y) (1 - sqrt(x)), both minimised (ZDT1's shape with one distance variable), and the
constraint x >= 0.2 (g = 0.2 - x <= 0). Its Pareto front is y = 0, x in [0.2, 1]:
f2 = 1 - sqrt(f1). ``die_once``: a file path; the worker evaluating a candidate with x > 0.9
first creates it and dies (os._exit), to check what a dead worker costs.
``tally``: a file path; every evaluation appends one line to it, so that evaluations made twice
(a batch run again) can be counted across processes.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class KnownFront:
    die_once: str | None = None
    tally: str | None = None

    variable_columns = ["x", "y"]
    bounds = ([0.0, 0.0], [1.0, 1.0])
    objective_columns = ["f1", "f2"]
    senses = ["min", "min"]
    constraint_columns = ["g_x"]

    def evaluate(self, v):
        x, y = float(v[0]), float(v[1])
        if self.die_once is not None and x > 0.9 and not Path(self.die_once).exists():
            Path(self.die_once).write_text("died\n")
            os._exit(3)
        if self.tally is not None:
            fd = os.open(self.tally, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            try:
                os.write(fd, f"{x!r} {y!r}\n".encode())  # one write: whole lines
            finally:
                os.close(fd)
        return [x, (1.0 + 10.0 * y) * (1.0 - math.sqrt(x))], [0.2 - x], "ok"

    @staticmethod
    def front(f1: float) -> float:
        """The known front: f2 of the optimum at f1 in [0.2, 1]."""
        return 1.0 - math.sqrt(f1)
