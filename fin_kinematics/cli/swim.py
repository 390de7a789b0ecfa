"""``fin-kinematics swim``: the manta robot free in the water, both fins on their gaits.

The body's 6-DoF motion from the fins' prescribed gaits (each fin's closed loop from its servo
angles), the water's loads on the fins and the hull, weight and buoyancy; the measures a builder
asks (speed, bobbing, turning, rising, station keeping, cost of transport); with ``--out`` the
body's trajectory as CSV, its plots, and ``swim.html``: a self-contained meshcat page of the robot
swimming with its trail (:mod:`fin_kinematics.viz.swim_animation`). Angles in degrees, lengths in
m for the path.
"""

from __future__ import annotations

import json
import math
import sys

from ..errors import FinValueError
from .input_args import add_source_args

#: The defaults of the run.
DURATION = 10.0
RATE = 500.0
#: The claims' runs: two periods of the 0.15 Hz CPG, at a rate that agrees with 500 Hz.
CLAIMS_DURATION = 14.0
CLAIMS_RATE = 100.0


def register(sub) -> None:
    p = sub.add_parser(
        "swim", help="the two-fin manta free in the water: speed, bobbing, turning, cost",
        description="Swim the manta robot: its hull on a floating base, both fins' loops closed "
                    "on their gaits (prescribed servo angles), the water's loads on the fins "
                    "(quasi-steady blade elements or normal-force strips, body motion included) and on the hull (added "
                    "mass, quadratic drag), weight and buoyancy; integrated at a fixed step. "
                    "Angles in degrees.")
    src = p.add_argument_group("gait (one of --scenario, --signal, --input; default: the CPG)")
    add_source_args(src, "a signal file: header t_s, alpha_deg, beta_deg (or alpha_rad, "
                         "beta_rad); give --period if it repeats")
    src.add_argument("--period", type=float, default=None, metavar="S",
                     help="with --signal: its period (the run repeats it)")
    src.add_argument("--k", type=float, default=None, metavar="K",
                     help="flap share on the spatial mechanism, [0, 1] (default 1: the 2-DoF fin)")
    sides = p.add_argument_group("each fin")
    sides.add_argument("--left-scale", type=float, default=1.0, metavar="S",
                       help="scale the left fin's flap and pitch, [0, 1] (0 holds it still)")
    sides.add_argument("--right-scale", type=float, default=1.0, metavar="S",
                       help="scale the right fin's flap and pitch, [0, 1]")
    sides.add_argument("--lag", type=float, default=0.0, metavar="DEG",
                       help="the right fin lags the left by this phase of the cycle (periodic "
                            "gaits; default 0)")
    run = p.add_argument_group("the run")
    run.add_argument("--duration", type=float, default=DURATION, metavar="S",
                     help=f"swimming time (default {DURATION:g})")
    run.add_argument("--rate", type=float, default=RATE, metavar="HZ",
                     help=f"integration rate, whole steps per gait period (default {RATE:g})")
    run.add_argument("--integrator", choices=("heun", "euler"), default="heun",
                     help="Heun's second-order (default) or semi-implicit Euler")
    body = p.add_argument_group("water and body")
    body.add_argument("--density", type=float, default=None, metavar="KG_M3",
                      help="water density (default 1000; sea water 1025)")
    body.add_argument("--c-n", type=float, default=None, metavar="C",
                      help="the fins' flat-plate normal-force coefficient (default 1.28)")
    body.add_argument("--strips", type=int, default=None, metavar="N",
                      help="spanwise strips per wetted surface (default 10)")
    body.add_argument("--chord-panels", type=int, default=None, metavar="N",
                      help="panels per strip along the chord (default 4)")
    body.add_argument("--planform", choices=("tip+skin", "tip"), default="tip+skin",
                      help="the fins' wetted surfaces (default tip+skin)")
    body.add_argument("--model", choices=("blade", "normal"), default="blade",
                      help="the fins' water: blade elements with circulation and the flexible "
                           "tip plate (default), or the normal-force strips")
    body.add_argument("--buoyancy-offset", type=float, default=None, metavar="MM",
                      help="centre of buoyancy above the centre of mass (default 20: pitch and "
                           "roll stable; 0: indifferent)")
    body.add_argument("--buoyancy-excess", type=float, default=0.0, metavar="N",
                      help="buoyancy beyond the weight (default 0: neutral)")
    p.add_argument("--servos", metavar="TOML", help="a servo spec file (default: the packaged one)")
    p.add_argument("--no-check-limits", dest="check_limits", action="store_false",
                   help="swim a gait that breaks a loop, joint or servo limit instead of "
                        "refusing it")
    p.add_argument("--clip", action="store_true",
                   help="slow the gait down to meet the servos' speed and acceleration limits "
                        "(a warning says by how much)")
    p.add_argument("--out", metavar="DIR",
                   help="write trajectory.csv, summary.json, path.png, speed.png and swim.html "
                        "(the robot swimming with its trail, a self-contained meshcat page) "
                        "into DIR")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    claims = p.add_argument_group("the paper's locomotion claims (2-DoF against 3-DoF)")
    claims.add_argument("--claims", action="store_true",
                        help="swim the claims' runs (the CPG, k = 1 against k = 0.4, matched "
                             "power and speed; the gait options are not used) and write "
                             "summary.md and summary.json into --out")
    claims.add_argument("--claims-duration", type=float, default=None, metavar="S",
                        help=f"each claim run's time (default {CLAIMS_DURATION:g}: two periods)")
    claims.add_argument("--claims-rate", type=float, default=None, metavar="HZ",
                        help=f"the claim runs' integration rate (default {CLAIMS_RATE:g})")
    claims.add_argument("--claims-rise-limit", type=float, default=None, metavar="S",
                        help="the longest rise from rest the emergence claim swims, (0, 3600] "
                             "(default 600; a fin that climbs too slowly to rise 1 m in it "
                             "is not compared)")
    p.set_defaults(func=_swim)


def _motion(args, rate: float):
    """(motion, k, name) of the gait options; periodic inputs at whole steps per period."""
    from ..dynamics.cycles import cpg_cycles
    from ..inputs import natural, read_signal
    from ..scenarios import scenario
    from ..validation import positive_number
    from .power import _input_options
    rate = positive_number("--rate", rate, "Hz")
    if not 10.0 <= rate <= 20000.0:
        raise FinValueError(f"--rate = {rate:g} Hz must lie in [10, 20000]")
    args.cycles = None
    args.samples_per_cycle = None
    kind = _input_options(args)
    if kind == "scenario":
        if args.k is not None:
            raise FinValueError(f"--k = {args.k:g} with --scenario {args.scenario}: the scenario "
                                f"sets k; drop one of them")
        sc = scenario(args.scenario)
        if sc.input == "cpg":
            m = cpg_cycles(samples_per_cycle=max(16, round(rate / 0.15)))
        else:
            m = natural(rate=rate)
        if (sc.alpha_scale, sc.beta_scale) != (1.0, 1.0):
            m = m.scaled(sc.alpha_scale, sc.beta_scale)
        return m, sc.k, f"scenario {sc.number}: {sc.name}"
    if kind == "signal":
        m = read_signal(args.signal, period=args.period)
    elif kind == "natural":
        duration = 6.6 - args.phase if args.phase > 0 else 6.6
        if not duration > 0:
            raise FinValueError(f"--phase = {args.phase:g} s leaves no time in the natural fit's "
                                f"window: t + phi must stay in [0, 6.6] s, so --phase < 6.6")
        m = natural(args.phase, duration, rate)
    else:
        f = positive_number("--f", args.f, "Hz")
        m = cpg_cycles(f, math.radians(args.alpha_max), math.radians(args.beta_max), 1,
                       max(16, round(rate / f)))
    if (args.alpha_scale, args.beta_scale) != (1.0, 1.0):
        m = m.scaled(args.alpha_scale, args.beta_scale)
    k = 1.0 if args.k is None else args.k
    return m, k, f"{m.name}, k = {k:g}"


def _claims(args) -> int:
    """``swim --claims``: the paper's locomotion claims, 2-DoF against 3-DoF."""
    from ..output import output_path, staged_dir
    from ..validation import positive_number
    given = [o for o in ("scenario", "signal", "input", "f", "alpha_max", "beta_max", "phase",
                         "alpha_scale", "beta_scale", "period", "k")
             if getattr(args, o, None) is not None]
    given += [o for o, default in (("left_scale", 1.0), ("right_scale", 1.0), ("lag", 0.0))
              if getattr(args, o) != default]
    if given:
        opt = "--" + given[0].replace("_", "-")
        raise FinValueError(f"{opt} with --claims: the claims swim their own gaits (the CPG, "
                            f"k = 1 against k = 0.4); drop {opt}")
    d = positive_number("--claims-duration", CLAIMS_DURATION if args.claims_duration is None
                        else args.claims_duration, "s")
    if d > 600.0:
        raise FinValueError(f"--claims-duration = {d:g} s must be at most 600")
    r = positive_number("--claims-rate", CLAIMS_RATE if args.claims_rate is None
                        else args.claims_rate, "Hz")
    if not 10.0 <= r <= 2000.0:
        raise FinValueError(f"--claims-rate = {r:g} Hz must lie in [10, 2000]")
    from ..swim.claims import RISE_LIMIT, summary_markdown, swim_claims, verdict_lines
    lim = RISE_LIMIT if args.claims_rise_limit is None else positive_number(
        "--claims-rise-limit", args.claims_rise_limit, "s")
    if lim > 3600.0:
        raise FinValueError(f"--claims-rise-limit = {lim:g} s must be at most 3600")
    out = output_path(args.out) if args.out is not None else None
    res = swim_claims(d, r, args.model, rise_limit=lim,
                      log=lambda s: print(f"fin-kinematics swim: {s}", file=sys.stderr))
    doc = {**res, "claims": [c.to_dict() for c in res["claims"]]}
    if out is not None:
        with staged_dir(out) as tmp:
            (tmp / "summary.md").write_text(summary_markdown(res) + "\n")
            (tmp / "summary.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    if args.json:
        print(json.dumps(doc, indent=1, allow_nan=False))
        return 0
    print(f"swim claims: {res['runs_swum']} runs of {d:g} s at {r:g} Hz, {args.model} water; "
          f"3-DoF k = {res['k_3dof']:g}")
    for line in verdict_lines(res):
        print(line)
    if out is not None:
        print(f"wrote {out}/summary.md, summary.json")
    return 0


def _swim(args) -> int:
    if args.claims:
        return _claims(args)
    for opt in ("claims_duration", "claims_rate", "claims_rise_limit"):
        if getattr(args, opt) is not None:
            flag = "--" + opt.replace("_", "-")
            raise FinValueError(f"{flag} = {getattr(args, opt):g} without --claims: it sets the "
                                f"claims' runs; add --claims or drop {flag}")
    from ..dynamics.hydro import Water
    from ..output import output_path, staged_dir
    from ..validation import finite_number, positive_number
    positive_number("--duration", args.duration, "s")
    if args.duration > 3600.0:
        raise FinValueError(f"--duration = {args.duration:g} s must be at most 3600")
    for opt in ("left_scale", "right_scale"):
        s = finite_number("--" + opt.replace("_", "-"), getattr(args, opt), "")
        if not 0.0 <= s <= 1.0:
            raise FinValueError(f"--{opt.replace('_', '-')} = {s:g} must lie in [0, 1]")
    finite_number("--lag", args.lag, "deg")
    out = output_path(args.out) if args.out is not None else None
    motion, k, name = _motion(args, args.rate)
    if args.lag != 0.0 and motion.period is None:
        raise FinValueError(f"--lag = {args.lag:g} deg needs a periodic gait ({motion.name!r} "
                            f"has no period)")
    if motion.period is None and args.duration > motion.duration + 1e-9:
        raise FinValueError(f"--duration = {args.duration:g} s must not exceed the input "
                            f"{motion.name!r}'s {motion.duration:g} s (it has no period to "
                            f"repeat)")
    changes = {"planform": args.planform, "model": args.model}
    for opt in ("density", "c_n", "strips", "chord_panels"):
        if getattr(args, opt) is not None:
            changes[opt] = getattr(args, opt)
    water = Water(**changes)
    from ..description.parameters import default_parameters
    from ..robot import load_robot
    from ..servos import load_servos, load_wire
    from ..swim.gait import Gait
    from ..swim.hull import Hull
    from ..swim.measures import electrical_power, summarize
    from ..swim.swimmer import Swimmer
    from ..swim.blade_water import BladeWater
    from ..swim.water import StripWater
    hull_kw = {"density": water.density, "buoyancy_excess": args.buoyancy_excess}
    if args.buoyancy_offset is not None:
        hull_kw["buoyancy_offset"] = finite_number("--buoyancy-offset", args.buoyancy_offset,
                                                   "mm") / 1000.0
    hull = Hull.from_parameters(default_parameters(), **hull_kw)
    servos = load_servos(args.servos)
    from ..compliant import CompliantJoint
    wire = load_wire(args.servos) or CompliantJoint.from_parameters(default_parameters())
    robot = load_robot()
    gait = Gait(motion, k, (args.left_scale, args.right_scale), math.radians(args.lag))
    fins_water = (BladeWater if water.model == "blade" else StripWater)(robot, water)
    swimmer = Swimmer(robot, fins_water, hull, compliant=wire)
    from ..swim.gait import prescribe
    from ..swim.servo_limits import check_torques, slowdown, slowed
    fins = prescribe(robot, swimmer.model, gait, args.rate, args.duration,
                     check_limits=args.check_limits)
    factor, why = slowdown(fins, servos, wire)
    if factor > 1.0:
        if args.clip:
            gait = slowed(gait, factor * (1.0 + 1e-9))
            name = f"{name} (slowed x{factor:.4g})"
            print(f"fin-kinematics swim: warning: the gait slowed down x{factor:.4g} ({why})",
                  file=sys.stderr)
            fins = prescribe(robot, swimmer.model, gait, args.rate, args.duration,
                             check_limits=args.check_limits)
        elif args.check_limits:
            from ..errors import LimitError
            raise LimitError(f"{why} (--clip slows the gait to meet it)", limit="servo_speed",
                             value=factor, lower=0.0, upper=1.0)
    run = swimmer.run(gait, args.duration, args.rate, integrator=args.integrator, fins=fins)
    if args.check_limits:
        check_torques(run, servos, wire)
    summary = summarize(run, servos, wire)
    d = summary.to_dict()
    d = {"gait": name, "left_scale": args.left_scale, "right_scale": args.right_scale,
         "lag_deg": args.lag, "water_model": water.model, **d}
    if out is not None:
        from ..swim.output import plot_path, plot_speed, write_csv
        from ..viz.swim_animation import swim_scene
        with staged_dir(out) as tmp:
            write_csv(run, electrical_power(run, servos, wire), tmp / "trajectory.csv")
            (tmp / "summary.json").write_text(json.dumps(d, indent=1, allow_nan=False) + "\n")
            plot_path(run, tmp / "path.png", f"the manta's path: {name}")
            plot_speed(run, tmp / "speed.png", f"the manta's speed: {name}")
            scene = swim_scene(robot.left, run.t, run.position, run.orientation,
                               swimmer.robot_configurations(run))
            scene.viewer.save_html(tmp / "swim.html", title=f"the manta swimming: {name}")
    if args.json:
        print(json.dumps(d, indent=1, allow_nan=False))
        return 0

    def opt(x, fmt, unit):
        return "—" if x is None else f"{x:{fmt}} {unit}"

    print(f"swim {name}: {summary.duration:g} s at {1.0 / summary.step:.4g} Hz "
          f"({args.integrator}); measured over the last {summary.window:.4g} s"
          f"{'' if summary.steady else ' (fewer than two gait periods: not steady)'}")
    print(f"speed {summary.speed:.4f} m/s; heave ±{summary.heave_amplitude * 1000:.1f} mm, "
          f"pitch ±{math.degrees(summary.pitch_amplitude):.2f} deg, "
          f"roll ±{math.degrees(summary.roll_amplitude):.2f} deg")
    print(f"yaw rate {round(math.degrees(summary.yaw_rate), 3) + 0.0:.3f} deg/s; turning radius "
          f"{opt(summary.turn_radius, '.3f', 'm')}; rise of 1 m {opt(summary.rise_time, '.2f', 's')};"
          f" largest drift {summary.station_drift:.3f} m")
    print(f"electrical {summary.electrical:.3f} W; cost of transport "
          f"{opt(summary.cost_of_transport, '.2f', 'J/(kg m)')}; thrust {summary.mean_thrust:.4f} N,"
          f" hull drag {summary.mean_drag:.4f} N")
    if out is not None:
        print(f"wrote {out}/trajectory.csv, summary.json, path.png, speed.png, swim.html")
    return 0
