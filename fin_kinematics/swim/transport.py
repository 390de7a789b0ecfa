"""A design's cost of transport: the two-fin manta of its parameters swimming its gait (SI).

The robot is built straight from the design (:meth:`Robot.from_parameters
<fin_kinematics.robot.Robot.from_parameters>`: both fins and the hull, no xacro); its hull and
its sheets' stiffness are the design's too. It swims from rest on the CPG of eqs. 19-20 (both
fins alike: no lag, full scale, the flap share k) for :data:`PERIODS` gait periods at
:data:`RATE` (whole steps per period, Heun), in the default fins' water of ``fin-kinematics
swim`` (:class:`~.blade_water.BladeWater`), and :func:`~.measures.summarize` measures it over
its last period: the cost of transport is the servos' electrical energy over (total mass × the
path) [J/(kg m)].

The servos' limits are checked as ``fin-kinematics swim`` checks them: a loop or joint limit
broken at the run's samples raises :class:`LimitError` (as ``swim`` refuses the gait); the
speed and acceleration limits (:func:`~.servo_limits.slowdown`) and the torque limits (the peak
of :func:`~.measures.summarize`, the wire servo's at its pulley, the criterion of
:func:`~.servo_limits.check_torques`) are given as constraints, each feasible when <= 0:

- ``g_swim_servo_rate``: the slowdown factor − 1 (0 within every speed and acceleration limit);
- ``g_swim_servo_torque``: the largest peak torque / its limit − 1 over both fins' servos;
- ``g_swim_moving``: (:data:`MIN_SPEED` − |the mean surge speed|) / :data:`MIN_SPEED`. A robot
  that makes no headway has no cost of transport worth the name: the summary's path counts the
  bobbing too, so energy over a path that goes nowhere would look finite. It is infeasible (its
  cost of transport NaN) rather than penalised: a penalty would need a scale that ranks it
  against the swimmers; a constraint keeps it off the front and still ranks it by how far it is
  from moving. Headway backwards counts (the model's slow gaits drift backwards, see
  docs/swim.md): the cost is the energy per kg and metre either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

#: Gait periods swum from rest; the measures are taken over the last one.
PERIODS = 2
#: Integration rate [Hz] (whole steps per period: round(period · rate)).
RATE = 100.0
#: The least |mean surge speed| that counts as swimming [m/s].
MIN_SPEED = 1e-3
#: The constraint columns, in order.
CONSTRAINTS = ("g_swim_servo_rate", "g_swim_servo_torque", "g_swim_moving")


@dataclass(frozen=True)
class TransportCost:
    """One swim's cost of transport [J/(kg m)] (NaN when it makes no headway), its mean
    surge speed [m/s], the values of :data:`CONSTRAINTS` and the run's summary."""

    cost_of_transport: float
    speed: float
    constraints: tuple[float, ...]
    summary: object


@lru_cache(maxsize=1)
def _servos():
    from ..servos import load_servos
    return load_servos()


def swim_gait(gait: dict):
    """The :class:`~.gait.Gait` of a gait dict (``f`` [Hz], ``alpha_max``, ``beta_max`` [rad],
    ``k``), sampled at :data:`RATE`, and its run's duration [s]."""
    from ..dynamics.cycles import cpg_cycles
    from .gait import Gait
    f = gait["f"]
    motion = cpg_cycles(f, gait["alpha_max"], gait["beta_max"], 1, max(16, round(RATE / f)))
    return Gait(motion, gait["k"]), PERIODS / f


def transport_cost(design: dict, gait: dict) -> TransportCost:
    """The cost of transport of design overrides ``design`` [SI] on ``gait`` (see the module's
    text); raises :class:`LimitError` when the run breaks a loop or joint limit."""
    from ..compliant import CompliantJoint
    from ..robot import Robot
    from .blade_water import BladeWater
    from .gait import prescribe
    from .measures import summarize
    from .servo_limits import slowdown
    from .swimmer import Swimmer
    robot = Robot.from_parameters(design)
    servos = _servos()
    wire = CompliantJoint.from_parameters(robot.params)
    swimmer = Swimmer(robot, BladeWater(robot), compliant=wire)
    g, duration = swim_gait(gait)
    fins = prescribe(robot, swimmer.model, g, RATE, duration, check_limits=True)
    factor, _ = slowdown(fins, servos, wire)
    run = swimmer.run(g, duration, RATE, fins=fins)
    summary = summarize(run, servos, wire)
    torque = max(peak / servos[name.split("_", 1)[1]].torque_limit_Nm
                 for name, peak in summary.torque_peak.items())
    cot = summary.cost_of_transport
    moving = abs(summary.speed) >= MIN_SPEED and cot is not None
    return TransportCost(float(cot) if moving else math.nan, summary.speed,
                         (factor - 1.0, torque - 1.0,
                          (MIN_SPEED - abs(summary.speed)) / MIN_SPEED), summary)


def measure(evaluation) -> tuple[float, list[float]]:
    """(cost of transport, constraint values) of a search candidate's evaluation (anything
    with its ``design`` overrides and ``gait`` dict [SI])."""
    t = transport_cost(evaluation.design, evaluation.gait)
    return t.cost_of_transport, list(t.constraints)
