"""The objectives a candidate can be judged by: a registry, name -> :class:`Objective`.

Each objective reads one number off a candidate's :class:`~.candidate.Evaluation` (SI): the
servos' power report of :mod:`fin_kinematics.dynamics.power` and the water's force of the strip
model. Adding one is one call of :func:`register`. Where the propulsive water model
(``fin_kinematics.dynamics.thrust``) is installed, the power report carries the thrust per cycle
(``report.thrust``, a ``ThrustReport``) and ``thrust`` [N] and ``thrust_per_W`` [N/W, per watt
of electrical input] are registered from it.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from typing import Callable

from ..errors import FinValueError


@dataclass(frozen=True)
class Objective:
    """``value(evaluation)`` [``unit``], to be maximised (``sense`` "max") or minimised.

    A *measured* objective (one with ``constraint_columns``) costs a run of its own and brings
    its own limits: its ``value(evaluation)`` gives (value, [one value per constraint column])
    and it is run only on a candidate within every limit of its cycle (see
    :meth:`FinProblem.evaluate <.candidate.FinProblem.evaluate>`)."""

    name: str
    unit: str
    sense: str
    description: str
    value: Callable
    constraint_columns: tuple[str, ...] = ()

    @property
    def column(self) -> str:
        """Its column in the CSV files, e.g. ``P_plus_W``."""
        unit = self.unit.replace("/", "_per_").replace(" ", "")
        return f"{self.name}_{unit}" if unit else self.name


OBJECTIVES: dict[str, Objective] = {}


def register(objective: Objective) -> Objective:
    """Add ``objective`` to :data:`OBJECTIVES` (replacing one of the same name)."""
    if objective.sense not in ("max", "min"):
        raise FinValueError(f"objective {objective.name}: sense {objective.sense!r} must be "
                            f"'max' or 'min'")
    OBJECTIVES[objective.name] = objective
    return objective


def objectives(names: str | list[str], extra: tuple[Objective, ...] = ()) -> list[Objective]:
    """The objectives named (a comma-separated string or a list), from :data:`OBJECTIVES` and
    ``extra`` (objectives a caller brings, e.g. one measured by a study this package does not
    import); unknown names raise :class:`FinValueError` listing the valid ones."""
    known = {**OBJECTIVES, **{o.name: o for o in extra}}
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    if not names:
        raise FinValueError(f"no objective given; valid: {', '.join(known)}")
    out = []
    for n in names:
        if n not in known:
            raise FinValueError(f"unknown objective {n!r}; valid: {', '.join(known)}")
        if known[n] in out:
            raise FinValueError(f"objective {n!r} is given twice")
        out.append(known[n])
    return out


def _torque_peak(e) -> float:
    return max(s.torque_peak for s in e.report.servos.values())


def _per_watt(e) -> float:
    return e.report.water_force_mean / e.report.electrical if e.report.electrical > 0 else 0.0


for _o in (
    Objective("P_plus", "W", "min", "the servos' mean positive mechanical power",
              lambda e: e.report.P_plus),
    Objective("electrical", "W", "min", "the servos' mean electrical input",
              lambda e: e.report.electrical),
    Objective("torque_peak", "N m", "min", "the largest peak servo torque",
              _torque_peak),
    Objective("water_force", "N", "max", "the mean magnitude of the water's force on the fin",
              lambda e: e.report.water_force_mean),
    Objective("water_force_per_W", "N/W", "max",
              "the mean water force per watt of electrical input", _per_watt),
):
    register(_o)


def _thrust(e):
    t = getattr(e.report, "thrust", None)
    if t is None:
        raise FinValueError("the power report has no thrust: the propulsive water model did "
                            "not run")
    return t


if importlib.util.find_spec("fin_kinematics.dynamics.thrust") is not None:
    register(Objective("thrust", "N", "max", "the mean thrust <F_x> per cycle",
                       lambda e: _thrust(e).thrust))
    register(Objective("thrust_per_W", "N/W", "max",
                       "the mean thrust per watt of electrical input",
                       lambda e: _thrust(e).thrust_per_electrical_W or 0.0))
