"""One candidate: a fin and a gait, evaluated over one whole cycle (SI).

The fin is built from its parameters (:meth:`Fin.from_parameters
<fin_kinematics.fin.Fin.from_parameters>`, no xacro); the gait is the CPG of eqs. 19-20 over one
period (:func:`~fin_kinematics.dynamics.cycles.cpg_cycles`), solved sample by sample with the
limits flagged, not enforced; then the closed-loop inverse dynamics with the water's strip
model and the servos' power (:func:`~fin_kinematics.dynamics.power.power_report`).

Constraints, each feasible when <= 0 (pymoo's convention), one per limit over the cycle:
``-(min margin + 1e-9) / scale`` for theta_1, theta_5, psi, dz_3, dz_4, ball_tilt (scale: the
limit's upper bound) and body_clearance (scale 10 mm); and per servo: peak torque / torque limit
- 1, peak speed / speed limit - 1, and -(the least torque-speed margin 1 - |u|/V).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from ..errors import FinError
from ..limits import LIMIT_NAMES, TOLERANCE
from .objectives import Objective, objectives
from .space import Space

SERVOS = ("theta_1", "theta_5", "psi")
#: The constraint columns, in order.
CONSTRAINTS = (*(f"g_{n}" for n in LIMIT_NAMES), *(f"g_{s}_torque" for s in SERVOS),
               *(f"g_{s}_speed" for s in SERVOS), *(f"g_{s}_torque_speed" for s in SERVOS))
#: The body clearance's constraint scale [m].
CLEARANCE_SCALE = 0.01


@dataclass
class Evaluation:
    """A candidate's fin, trajectory and power report (what objectives read)."""

    design: dict
    gait: dict
    fin: object
    trajectory: object
    report: object


@lru_cache(maxsize=1)
def _servos():
    from ..servos import load_servos
    return load_servos()


def evaluate(design: dict, gait: dict, samples: int) -> Evaluation:
    """The :class:`Evaluation` of design overrides and a gait [SI]; raises FinError when the
    fin cannot be built or its loop cannot close over the cycle."""
    from ..dynamics.cycles import cpg_cycles
    from ..dynamics.inverse_dynamics import FinDynamics
    from ..dynamics.power import power_report
    from ..fin import Fin
    from ..trajectory import solve_trajectory
    fin = Fin.from_parameters(design)
    motion = cpg_cycles(gait["f"], gait["alpha_max"], gait["beta_max"], cycles=1,
                        samples_per_cycle=samples)
    traj = solve_trajectory(fin, motion, gait["k"], check_limits=False)
    report = power_report(FinDynamics(fin), traj, _servos())
    return Evaluation(design, gait, fin, traj, report)


def constraints(e: Evaluation) -> list[float]:
    """The values of :data:`CONSTRAINTS` (<= 0: feasible)."""
    out = []
    for n in LIMIT_NAMES:
        lim = e.fin.limits[n]
        scale = CLEARANCE_SCALE if n == "body_clearance" else abs(lim.upper)
        out.append(-(float(e.trajectory.margins[n].min()) + TOLERANCE) / scale)
    specs = _servos()
    servos = e.report.servos
    out += [servos[s].torque_limit_share - 1.0 for s in SERVOS]
    out += [servos[s].speed_peak / math.radians(specs[s].speed_max_deg_s) - 1.0 for s in SERVOS]
    out += [-servos[s].margin_min for s in SERVOS]
    return out


@dataclass(frozen=True)
class FinProblem:
    """The search over a :class:`~.space.Space` with named objectives (picklable: what a
    worker receives). ``extra``: objectives beyond the registry's that the names may pick
    (sent with the problem, so a worker needs no registration of its own)."""

    space: Space
    objective_names: tuple[str, ...]
    extra: tuple[Objective, ...] = ()

    @property
    def objectives(self) -> list[Objective]:
        return objectives(list(self.objective_names), self.extra)

    @property
    def variable_columns(self) -> list[str]:
        return [v.column for v in self.space.variables]

    @property
    def bounds(self) -> tuple[list[float], list[float]]:
        """Lower and upper bounds in the CSV's units (mm, deg, ...)."""
        return ([v.lower / v.factor for v in self.space.variables],
                [v.upper / v.factor for v in self.space.variables])

    @property
    def objective_columns(self) -> list[str]:
        return [o.column for o in self.objectives]

    @property
    def senses(self) -> list[str]:
        return [o.sense for o in self.objectives]

    @property
    def constraint_columns(self) -> list[str]:
        """:data:`CONSTRAINTS`, then those of the measured objectives."""
        return [*CONSTRAINTS, *(c for o in self.objectives for c in o.constraint_columns)]

    def si(self, x) -> tuple[dict, dict]:
        """(design, gait) [SI] of a point in the CSV's units."""
        return self.space.values([xi * v.factor for xi, v in zip(x, self.space.variables)])

    def evaluate(self, x) -> tuple[list[float], list[float], str]:
        """(objective values, constraint values, status) of the point ``x`` (CSV units);
        a fin that cannot be built or closed (or a measured objective's run that raises):
        NaN objectives, infinite constraints and the reason as the status. A measured
        objective is run only when the cycle keeps every limit: on a candidate that breaks one
        (infeasible already) its value and constraints are NaN, not measured."""
        design, gait = self.si(x)
        objs = self.objectives
        try:
            e = evaluate(design, gait, self.space.samples)
            G = constraints(e)
            within = all(g <= 0.0 for g in G)
            F, extra = [], []
            for o in objs:
                if not o.constraint_columns:
                    F.append(float(o.value(e)))
                elif within:
                    value, g = o.value(e)
                    F.append(float(value))
                    extra += [float(v) for v in g]
                else:
                    F.append(math.nan)
                    extra += [math.nan] * len(o.constraint_columns)
            return F, G + extra, "ok"
        except FinError as err:
            reason = str(err).splitlines()[0].replace(",", ";")[:160]
            return ([math.nan] * len(objs), [math.inf] * len(self.constraint_columns),
                    f"error: {type(err).__name__}: {reason}")
