"""The paper's locomotion hypotheses as claims: the 2-DoF fin (k = 1) against the 3-DoF fin
(k < 1) swimming free, like for like.

The paper (§1, §4, §5) says the third DoF improves locomotion: autonomy (speed and cost of
transport), "hovering or fast emergence to the surface will have a better performance", and
"high-performance maneuvers with small movements". Each claim compares the two fins on the CPG
gait (eqs. 19-20) with the 3-DoF fin's flap scale (its α amplitude) matched by a secant search:

- **speed** at the same electrical power (the 3-DoF fin's α scale set so that its mean electrical
  power equals the 2-DoF fin's at full amplitude): higher speed wins;
- **cost of transport** at the same speed (the 2-DoF fin's α scale set so that its speed equals
  the power-matched 3-DoF fin's), per metre of forward progress (:func:`net_cost`): lower wins;
- **hover**: from rest, both fins at a small flap (the 2-DoF fin at :data:`HOVER_SCALE`, the
  3-DoF fin at the same electrical power): the station drift (largest distance from the start
  over the run); smaller wins;
- **turning**: one fin's flap scaled down (:data:`TURN_SCALES`, the other at full), the 3-DoF
  fin at the 2-DoF fin's electrical power at each scale: the smallest turning radius over those
  scales within the limits (smaller wins) and the yaw rate there;
- **emergence**: the gait with a pitch bias (:data:`RISE_BETA_SCALE`, :data:`RISE_BIAS`), the
  3-DoF fin at the same electrical power: the time to rise :data:`RISE_HEIGHT` from rest (lower
  wins), each fin swum from rest until it has risen that far (at most ``rise_limit``); the
  climb rate of the short runs says how long to swim — see :data:`RISE_WHY`.

A rule compares the ratio r = 3-DoF / 2-DoF (for "higher wins" measures its inverse is used, so
r < 1 always means the 3-DoF fin is better): wins when r < 1 − :data:`TIE`, ties within
:data:`TIE`, loses when r > 1 + :data:`TIE`; the verdict on the paper's claim ("the 3-DoF fin
does better") is :data:`HOLDS`, :data:`PARTLY` or :data:`FAILS` respectively.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import FinValueError
from ..verdicts import FAILS, HOLDS, PARTLY, Claim, borderline
from .measures import RISE

#: The relative band within which the two fins tie (0.05: 5 %).
TIE = 0.05
#: The three outcomes, in the 3-DoF fin's words.
WINS, TIES, LOSES = "wins", "ties", "loses"
#: The verdict on "the 3-DoF fin does better" for each outcome.
VERDICT_OF = {WINS: HOLDS, TIES: PARTLY, LOSES: FAILS}
#: The verdict of a claim this model cannot test.
UNTESTED = "not tested"
#: The rule, in words.
RULE = (f"r = 3-DoF / 2-DoF (for a higher-is-better measure, 2-DoF / 3-DoF): the 3-DoF fin "
        f"wins (holds) when r < {1 - TIE:g}, ties (partly) when |r - 1| <= {TIE:g}, loses "
        f"(does not hold) when r > {1 + TIE:g}")
#: The claims' gait: the CPG of eqs. 19-20 at its frequency [Hz] (60 deg flap, 25 deg pitch).
F_CPG = 0.15
#: The 3-DoF fin's flap share (scenario 2's).
K3 = 0.4
#: The hovering gait's flap scale (the 2-DoF fin's α and β scale).
HOVER_SCALE = 0.3
#: The emergence gait: the CPG with β scaled and offset (a pitch bias that makes lift) [rad].
RISE_BETA_SCALE = 0.5
RISE_BIAS = math.radians(8.0)
#: The scales of the slower fin in the turning runs (the other at full flap).
TURN_SCALES = (0.5, 0.0)
#: The secant search's tolerance (relative, on the matched measure) and its iterations.
MATCH_TOL = 0.01
MATCH_ITERATIONS = 6
#: The range of the α scale the search may try.
SCALE_RANGE = (0.2, 1.6)
#: The emergence claim's height [m] (the summaries' rise time's) and the longest rise it
#: swims [s].
RISE_HEIGHT = RISE
RISE_LIMIT = 600.0
#: What the emergence claim measures, and what it does not.
RISE_WHY = ("the rise time is the first time the body is 1 m above its start, swum from rest "
            "(the start's transient included); the body is neutrally buoyant, so only the fins "
            "lift it; the climb rate (height gained over the short run's whole periods over "
            "their duration) only sets how long each rise is swum")


def outcome(value_2dof: float, value_3dof: float, higher_is_better: bool) -> tuple[float, str]:
    """(r, wins/ties/loses) of the rule (see the module's text); r < 1: the 3-DoF fin better."""
    for name, v in (("2-DoF value", value_2dof), ("3-DoF value", value_3dof)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise FinValueError(f"{name} = {v!r} must be a finite positive number")
    r = value_2dof / value_3dof if higher_is_better else value_3dof / value_2dof
    if r < 1.0 - TIE:
        return r, WINS
    if r > 1.0 + TIE:
        return r, LOSES
    return r, TIES


def secant(f, x0: float, x1: float, target: float, tol: float = MATCH_TOL,
           iterations: int = MATCH_ITERATIONS, bounds: tuple[float, float] = SCALE_RANGE):
    """(x, f(x), evaluations) with |f(x) / target − 1| <= ``tol`` by the secant method from x0,
    x1 (x kept in ``bounds``; a step whose run breaks a limit, :class:`LimitError`, is halved
    back, at most 4 times); raises :class:`FinValueError` when it does not converge."""
    from ..errors import LimitError
    f0, f1 = f(x0), f(x1)
    n = 2
    for _ in range(iterations):
        if abs(f1 / target - 1.0) <= tol:
            return x1, f1, n
        if f1 == f0:
            break
        x2 = x1 - (f1 - target) * (x1 - x0) / (f1 - f0)
        x2 = min(max(x2, bounds[0]), bounds[1])
        for _ in range(4):   # a step past a limit: halve it back towards x1
            try:
                f2 = f(x2)
                break
            except LimitError:
                n += 1
                x2 = 0.5 * (x1 + x2)
        else:
            break
        x0, f0, x1, f1 = x1, f1, x2, f2
        n += 1
    if abs(f1 / target - 1.0) <= tol:
        return x1, f1, n
    raise FinValueError(f"the secant match did not reach {tol:.0%} of {target:.6g} in {n} "
                        f"evaluations (last x = {x1:.6g}, f = {f1:.6g})")


@dataclass
class Bench:
    """The runs' shared set-up: robot, water, hull, servos; :meth:`measure` swims one gait."""

    duration: float
    rate: float
    model: str = "blade"

    def __post_init__(self):
        from ..compliant import CompliantJoint
        from ..description.parameters import default_parameters
        from ..dynamics.hydro import Water
        from ..robot import load_robot
        from ..servos import load_servos
        from .blade_water import BladeWater
        from .swimmer import Swimmer
        from .water import StripWater
        self.robot = load_robot()
        self.servos = load_servos()
        self.wire = CompliantJoint.from_parameters(default_parameters())
        water = Water(model=self.model)
        fins = (BladeWater if self.model == "blade" else StripWater)(self.robot, water)
        self.swimmer = Swimmer(self.robot, fins, compliant=self.wire)
        self.runs = 0

    def measure(self, k: float, alpha_scale: float = 1.0, beta_scale: float = 1.0,
                scale: tuple[float, float] = (1.0, 1.0), beta_bias: float = 0.0,
                duration: float | None = None, check_torques: bool = True):
        """The :class:`SwimSummary` of the CPG (0.15 Hz, 60 deg, 25 deg) with flap share k, its
        α and β scaled, β offset by ``beta_bias`` [rad], each fin scaled, from rest (limits
        checked; the servos' torques unless ``check_torques`` is false), for ``duration`` [s]
        (default the bench's); the run itself is kept as :attr:`last`."""
        duration = self.duration if duration is None else duration
        from ..dynamics.cycles import cpg_cycles
        from .gait import Gait, prescribe
        from .measures import summarize
        from .servo_limits import check_torques as check
        m = cpg_cycles(F_CPG, samples_per_cycle=max(16, round(self.rate / F_CPG)))
        if (alpha_scale, beta_scale) != (1.0, 1.0):
            m = m.scaled(alpha_scale, beta_scale)
        if beta_bias != 0.0:
            from dataclasses import replace
            m = replace(m, beta=m.beta + beta_bias,
                        name=f"{m.name}, beta + {math.degrees(beta_bias):g} deg")
        gait = Gait(m, k, scale)
        fins = prescribe(self.robot, self.swimmer.model, gait, self.rate, duration)
        run = self.swimmer.run(gait, duration, self.rate, fins=fins)
        if check_torques:
            check(run, self.servos, self.wire)
        self.runs += 1
        self.last = run
        return summarize(run, self.servos, self.wire)


    def rise(self, k: float, alpha_scale: float, climb: float, limit: float, log=None):
        """(summary, T, broken): the emergence gait swum from rest for T [s] until it has risen
        :data:`RISE_HEIGHT` or T reaches ``limit``; ``broken`` the servo limit it breaks before
        rising (None if none). The first T is whole periods a third longer than ``climb``
        [m/s] (the short run's) needs; the climb slows after the start, so a rise not reached
        is swum again, longer by what its second half's climb rate needs for the rest (at
        least a quarter longer). A torque limit broken before the rise ends it: a longer run
        swims the same start. ``log(T)`` hears each run's length."""
        from ..errors import LimitError
        from .servo_limits import check_torques
        period = 1.0 / F_CPG
        T = period * math.ceil((1.3 * RISE_HEIGHT / climb + self.duration) / period)
        while True:
            T = min(T, limit)
            if log is not None:
                log(T)
            r = self.measure(k, alpha_scale, RISE_BETA_SCALE, beta_bias=RISE_BIAS, duration=T,
                             check_torques=False)
            try:
                check_torques(self.last, self.servos, self.wire)
            except LimitError as e:
                if r.rise_time is None or self.last.t[e.sample] <= r.rise_time:
                    return r, T, str(e)
            if r.rise_time is not None or T >= limit:
                return r, T, None
            z, t = self.last.position[:, 2], self.last.t
            half = t.size // 2
            late = (z[-1] - z[half]) / (t[-1] - t[half])
            more = 1.3 * (RISE_HEIGHT - (z[-1] - z[0])) / late if late > 0 else T
            T = period * math.ceil((T + max(more, 0.25 * T)) / period)


def climb_rate(run) -> float:
    """The mean rate of rise over the run's window [m/s] (height gained over whole periods)."""
    from .measures import window
    w, _ = window(run)
    return float(run.position[w.stop, 2] - run.position[w.start, 2]) / float(
        run.t[w.stop] - run.t[w.start])


def net_cost(s) -> float:
    """Electrical energy per kg per metre of forward progress, P / (m |u|) [J/(kg m)] (the
    autonomy's measure: the summary's cost of transport counts the path, heave included)."""
    return s.electrical / (s.mass * abs(s.speed))


def _row(cid: str, paper: str, what: str, unit: str, v2: float, v3: float, higher: bool,
         subject: str, like_for_like: bool = True, note: str = "") -> Claim:
    r, out = outcome(v2, v3, higher)
    return Claim(
        id=cid, source="§1, §4, §5", subject=subject, paper=paper,
        measured=f"{what}: 2-DoF {v2:.4g} {unit}, 3-DoF {v3:.4g} {unit}; r = {r:.3f}: the "
                 f"3-DoF fin {out}",
        values={"2dof": v2, "3dof": v3, "ratio": r, "outcome": out, "unit": unit,
                "higher_is_better": higher},
        rule=RULE, verdict=VERDICT_OF[out], like_for_like=like_for_like,
        note="; ".join(n for n in (note, borderline(r, (1 - TIE, 1 + TIE), "r")) if n))


AUTONOMY = ("“it is possible to increase the autonomy of the robot due to the reduction in "
            "energy consumption” (§5); the third DoF improves locomotion (§1)")
HOVER = "“hovering or fast emergence to the surface will have a better performance” (§4)"
MANOEUVRE = "“high-performance maneuvers with small movements” in narrow spaces (§1, §5)"


def _match(f, cache: dict, x0: float, x1: float, target: float, value, **kw):
    """(x, like_for_like, note): the secant match of ``f`` to ``target``; when it fails (the
    target lies beyond the limits), the evaluated x whose ``value`` is nearest the target."""
    try:
        x, _, n = secant(f, x0, x1, target, **kw)
        return x, True, f"matched within {MATCH_TOL:.0%} in {n} runs"
    except FinValueError as e:
        x = min(cache, key=lambda a: abs(value(cache[a]) / target - 1.0))
        return x, False, (f"not like for like: the match failed ({e}); the nearest run "
                          f"(α x {x:.3f}) is {value(cache[x]) / target - 1.0:+.1%} off")


def swim_claims(duration: float = 14.0, rate: float = 100.0, model: str = "blade",
                log=None, rise_limit: float = RISE_LIMIT) -> dict:
    """Every claim (see the module's text) from runs of ``duration`` [s] at ``rate`` [Hz] (the
    rises up to ``rise_limit`` [s]); ``log(text)`` hears each stage. Speeds are compared by
    magnitude (the CPG may swim backwards: its sign is in the runs). Returns {"claims": [Claim], "runs": {...}, ...}."""
    say = log or (lambda s: None)
    b = Bench(duration, rate, model)
    runs = {}
    say("2-DoF, full flap")
    s2 = b.measure(1.0)
    runs["2dof"] = s2.to_dict()
    say("3-DoF at the 2-DoF's electrical power")
    c3 = {}

    def at(a):
        if a not in c3:
            c3[a] = b.measure(K3, a)
        return c3[a]
    a_p, lfl_p, note_p = _match(lambda a: at(a).electrical, c3, 1.0, 1.2, s2.electrical,
                                lambda s: s.electrical)
    s3p = c3[a_p]
    runs["3dof_same_power"] = {"alpha_scale": a_p, **s3p.to_dict()}
    say("2-DoF at the 3-DoF's speed")
    c2 = {1.0: s2}

    def at2(a):
        if a not in c2:
            c2[a] = b.measure(1.0, a)
        return c2[a]
    v_target = abs(s3p.speed)
    a_v, lfl_v, note_v = _match(lambda a: abs(at2(a).speed), c2, 1.0, 0.8, v_target,
                                lambda s: abs(s.speed))
    s2v = c2[a_v]
    runs["2dof_same_speed"] = {"alpha_scale": a_v, **s2v.to_dict()}
    claims = [
        _row("swim_speed", AUTONOMY, "steady speed (magnitude) at the same electrical power "
             f"({s2.electrical:.3g} W)", "m/s", abs(s2.speed), abs(s3p.speed), True,
             f"CPG 0.15 Hz; 2-DoF k = 1 full flap; 3-DoF k = {K3:g}, α x {a_p:.3f}",
             lfl_p, note_p),
        _row("cost_of_transport", AUTONOMY, f"cost of transport per metre of progress at the "
             f"same speed ({v_target:.3g} m/s)", "J/(kg m)", net_cost(s2v), net_cost(s3p),
             False,
             f"CPG 0.15 Hz; 3-DoF k = {K3:g}, α x {a_p:.3f} (the power-matched run); 2-DoF "
             f"k = 1, α x {a_v:.3f} (its speed matched to the 3-DoF's)",
             lfl_p and lfl_v, f"{note_v}; along the path, heave included (the runs' "
             f"cost_of_transport): 2-DoF {s2v.cost_of_transport:.4g}, 3-DoF "
             f"{s3p.cost_of_transport:.4g} J/(kg m)")]
    say("hover: both fins at a small flap")
    h2 = b.measure(1.0, HOVER_SCALE, HOVER_SCALE)
    h3 = {}

    def hover(a):
        if a not in h3:
            h3[a] = b.measure(K3, a, HOVER_SCALE)
        return h3[a]
    a_h, lfl_h, note_h = _match(lambda a: hover(a).electrical, h3, HOVER_SCALE,
                                HOVER_SCALE * 1.2, h2.electrical, lambda s: s.electrical,
                                bounds=(0.05, 1.0))
    runs["hover_2dof"] = h2.to_dict()
    runs["hover_3dof"] = {"alpha_scale": a_h, **h3[a_h].to_dict()}
    claims.append(_row(
        "hover_drift", HOVER, f"station drift over {duration:g} s from rest at the same "
        f"electrical power ({h2.electrical:.3g} W)", "m", h2.station_drift,
        h3[a_h].station_drift, False,
        f"CPG 0.15 Hz, α and β x {HOVER_SCALE:g} (2-DoF); 3-DoF k = {K3:g}, α x {a_h:.3f}, "
        f"β x {HOVER_SCALE:g}", lfl_h, note_h))
    say("emergence: a pitch bias")
    e2 = b.measure(1.0, 1.0, RISE_BETA_SCALE, beta_bias=RISE_BIAS)
    c2e = climb_rate(b.last)
    e3, c3e = {}, {}

    def rise(a):
        if a not in e3:
            e3[a] = b.measure(K3, a, RISE_BETA_SCALE, beta_bias=RISE_BIAS)
            c3e[a] = climb_rate(b.last)
        return e3[a]
    a_e, lfl_e, note_e = _match(lambda a: rise(a).electrical, e3, 1.0, 1.1, e2.electrical,
                                lambda s: s.electrical)
    runs["rise_2dof"] = {"climb_rate_m_s": c2e, **e2.to_dict()}
    runs["rise_3dof"] = {"alpha_scale": a_e, "climb_rate_m_s": c3e[a_e], **e3[a_e].to_dict()}
    rsubj = (f"CPG 0.15 Hz, β x {RISE_BETA_SCALE:g} + {math.degrees(RISE_BIAS):g} deg (2-DoF "
             f"full flap); 3-DoF k = {K3:g}, α x {a_e:.3f}")
    times, broken, swum = {}, {}, {}
    for label, k, a, climb in (("2dof", 1.0, 1.0, c2e), ("3dof", K3, a_e, c3e[a_e])):
        if not climb > 0 or RISE_HEIGHT / climb > rise_limit:
            continue    # it does not climb, or not fast enough to reach the height in time
        r, T, why_broken = b.rise(k, a, climb, rise_limit, lambda T, x=label[0]: say(
            f"emergence: the {x}-DoF fin rising {RISE_HEIGHT:g} m (up to {T:.0f} s)"))
        runs[f"rise_{label}"]["rise_swum_s"] = swum[label] = T
        runs[f"rise_{label}"]["rise_time_s"] = r.rise_time
        if why_broken is not None:
            runs[f"rise_{label}"]["rise_limit_broken"] = broken[label] = why_broken
        elif r.rise_time is not None:
            times[label] = r.rise_time
    rise_note = (f"{note_e}; climb rate over the short runs: 2-DoF {c2e:.3g} m/s, 3-DoF "
                 f"{c3e[a_e]:.3g} m/s; {RISE_WHY}")

    def not_risen(x):
        if x not in swum:
            return "does not climb fast enough to be swum"
        risen = runs[f"rise_{x}"]["rise_time_s"]
        after = (f"has not risen {RISE_HEIGHT:g} m after {swum[x]:.0f} s" if risen is None
                 else f"rises {RISE_HEIGHT:g} m only after it")
        if x in broken:
            return f"breaks a servo limit ({broken[x]}) and {after}"
        return after
    why = {x: not_risen(x) for x in ("2dof", "3dof") if x not in times}
    what = (f"time to rise {RISE_HEIGHT:g} m from rest within the servo limits at the same "
            f"electrical power ({e2.electrical:.3g} W)")
    if len(times) == 2:
        claims.append(_row("emergence", HOVER, what, "s", times["2dof"], times["3dof"], False,
                           rsubj, lfl_e, rise_note))
    elif len(times) == 1 and all(x in swum for x in why) and max(
            times.values()) < min(swum[x] for x in why):
        # one fin rose and the other had not by the time swum: that time is a lower bound on
        # its rise, so r is an upper bound (or a lower one) and the outcome is decided by it
        (x,) = why
        v = {**times, x: swum[x]}
        bound = (f"the {x[0]}-DoF fin {why[x]}, so its time is more than {swum[x]:.0f} s and "
                 f"r is {'an upper' if x == '2dof' else 'a lower'} bound")
        c = _row("emergence", HOVER, what, "s", v["2dof"], v["3dof"], False, rsubj, lfl_e,
                 f"{bound}; {rise_note}")
        c.values["bound"] = x
        claims.append(replace(c, measured=c.measured.replace(
            f"{x[0]}-DoF {v[x]:.4g} s", f"{x[0]}-DoF more than {v[x]:.4g} s")))
    else:
        claims.append(Claim(
            id="emergence", source="§4", subject=rsubj, paper=HOVER,
            measured="; ".join(f"the {x[0]}-DoF fin {w}" for x, w in why.items()), values={},
            rule=RULE, verdict=UNTESTED, note=rise_note))
    say("turning: one fin scaled down, the 3-DoF fin at the 2-DoF's power")
    turns, best, notes, lfl_t = {}, {}, [], True
    for sc in TURN_SCALES:
        t2 = b.measure(1.0, 1.0, scale=(1.0, sc))
        turns[f"2dof_right_{sc:g}"] = {"alpha_scale": 1.0, **t2.to_dict()}
        ct = {}

        def turn(a, sc=sc):
            if a not in ct:
                ct[a] = b.measure(K3, a, scale=(1.0, sc))
            return ct[a]
        a_t, ok, note = _match(lambda a: turn(a).electrical, ct, a_p, a_p * 0.95,
                               t2.electrical, lambda s: s.electrical)
        t3 = ct[a_t]
        lfl_t = lfl_t and ok
        notes.append(f"right x {sc:g}: 3-DoF α x {a_t:.3f}, {note}")
        turns[f"3dof_right_{sc:g}"] = {"alpha_scale": a_t, **t3.to_dict()}
        for label, t in (("2dof", t2), ("3dof", t3)):
            if t.turn_radius is not None and (label not in best
                                              or t.turn_radius < best[label][1].turn_radius):
                best[label] = (sc, t)
    runs["turns"] = turns
    subj = (f"CPG 0.15 Hz, right fin at {', '.join(f'{x:g}' for x in TURN_SCALES)} of its "
            f"flap; 2-DoF k = 1 (left fin full); 3-DoF k = {K3:g}, α matched to the 2-DoF "
            f"fin's electrical power at each scale")
    if len(best) == 2:
        (s2t, t2), (s3t, t3) = best["2dof"], best["3dof"]
        tnote = (f"{'; '.join(notes)}; at the smallest radius the electrical power is 2-DoF "
                 f"{t2.electrical:.3g} W, 3-DoF {t3.electrical:.3g} W "
                 f"({t3.electrical / t2.electrical - 1.0:+.1%})")
        claims.append(_row("turn_radius", MANOEUVRE, f"smallest turning radius (2-DoF right x "
                           f"{s2t:g}, 3-DoF right x {s3t:g})", "m", t2.turn_radius,
                           t3.turn_radius, False, subj, lfl_t, tnote))
        claims.append(_row("yaw_rate", MANOEUVRE, "yaw rate at the smallest radius", "deg/s",
                           abs(math.degrees(t2.yaw_rate)), abs(math.degrees(t3.yaw_rate)),
                           True, subj, lfl_t, tnote))
    else:
        claims.append(Claim(id="turn_radius", source="§1, §5", subject=subj, paper=MANOEUVRE,
                            measured="a fin swam straight at every scale", values={},
                            rule=RULE, verdict=UNTESTED, note="no turn to compare"))
    return {"duration_s": duration, "rate_hz": rate, "water_model": model, "k_3dof": K3,
            "tie": TIE, "match_tolerance": MATCH_TOL, "rule": RULE, "runs_swum": b.runs,
            "rise_limit_s": rise_limit,
            "claims": claims, "runs": runs}


def _numbers(v: dict) -> tuple[str, str, str]:
    """The 2-DoF and 3-DoF values and "= r" as text; a bound (a fin's time swum without its
    rise) as "> t", and r as the bound it then is."""
    b = v.get("bound")
    n = {k: f"{'> ' if b == k else ''}{v[k]:.4g}" for k in ("2dof", "3dof")}
    rel = {"2dof": "<", "3dof": ">"}.get(b, "=")
    return n["2dof"], n["3dof"], f"{rel} {v['ratio']:.3f}"


def summary_markdown(result: dict) -> str:
    """The claims as a markdown table per hypothesis."""
    lines = ["# The 3-DoF fin against the 2-DoF fin, swimming free", "",
             f"Runs of {result['duration_s']:g} s at {result['rate_hz']:g} Hz, "
             f"{result['water_model']} water, 3-DoF k = {result['k_3dof']:g}; "
             f"{result['runs_swum']} runs; matches within {result['match_tolerance']:.0%}.",
             "", f"Rule: {result['rule']}.", ""]
    for c in result["claims"]:
        lines += [f"## {c.id}", "", f"Paper: {c.paper}", "", f"Runs: {c.subject}", ""]
        if c.values:
            v = c.values
            n2, n3, r = _numbers(v)
            lines += ["| measure | 2-DoF | 3-DoF | ratio r | 3-DoF fin | verdict |",
                      "|---|---|---|---|---|---|",
                      f"| {c.measured.split(':')[0]} [{v['unit']}] | {n2} | {n3} | "
                      f"{r.removeprefix('= ')} | {v['outcome']} | {c.verdict} |", ""]
        else:
            lines += [f"Verdict: {c.verdict}.", ""]
        if c.note:
            lines += [f"Note: {c.note}.", ""]
    return "\n".join(lines)


def verdict_lines(result: dict) -> list[str]:
    """One aligned line per claim: id, outcome, verdict, the numbers."""
    w = max(len(c.id) for c in result["claims"])
    out = []
    for c in result["claims"]:
        if c.values:
            v = c.values
            n2, n3, r = _numbers(v)
            out.append(f"{c.id:<{w}}  3-DoF {v['outcome']:<5}  {c.verdict:<13}  2-DoF {n2}, "
                       f"3-DoF {n3} {v['unit']}, r {r}")
        else:
            out.append(f"{c.id:<{w}}  {'':<11}  {c.verdict:<13}  {c.measured}")
    return out
