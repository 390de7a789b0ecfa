"""What a search candidate costs and how the search scales, against baselines in the same run.

    python benchmarks/search_speed.py [--variants 8] [--candidates 8] [--transport 3] [--budget 32]
        [--engine-growth 500,2000,8000] [--growth 100,400,1600] [--json]

1. Building a variant: ``Fin.from_parameters`` (no xacro) against today's ``fk.load(**params)``
   (renders the xacro, with the packaged inertials) and against the xacro render with the
   variant's own inertials (``render_variant``, what a correct variant cost before), on random
   values of the default space's xacro-arg variables; the direct build with its solids' cache
   cold and warm. Target: >= 20x faster than ``fk.load``.
2. One candidate of the default space: build, limits over a CPG cycle of 100 samples, inverse
   dynamics with water and the servos' power, in this process (one core). Target: <= 15 ms.
   The same with the cost of transport as an objective (``--transport`` candidates that swim:
   the two-fin robot built from the candidate, two gait periods from rest at 100 Hz in the blade
   water), as a ratio to the plain candidate of the same run.
3. Candidates per second of a short search (``--budget`` candidates of the default space) on 1
   and 2 local worker processes and on a Dask LocalCluster of 1 and 2 workers, and the parallel
   efficiency (rate with 2 / rate with 1; target >= 1.7 on an idle 2-core machine), beside what
   the machine gives two processes of a pure CPU loop (the ceiling on a shared machine).
4. How the engine's own cost grows with the budget (the known-front problem, whose candidates
   cost nothing; ``--engine-growth 500,2000,8000``, one process each): time and peak memory per
   budget, their straight lines, and those at the largest budget checked against the smaller.
5. How a search of real fin candidates grows (``--growth 100,400,1600``, one process each, the
   default space on thrust_per_W and thrust): time and peak memory per budget, the straight
   lines fitted through them and what they give at 10^5 candidates.

Timings are the least over the variants or candidates (each a different one): on a shared
machine the least disturbed by other work; the load average is printed with them. The build
and the candidate are timed both on the wall clock and as this process's CPU time
(``time.process_time``): the wall time grows when other work holds the cores, the CPU time
much less, so the two tell a busy machine apart from a slow candidate.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fin_kinematics as fk
from fin_kinematics.description.generate import render_variant
from fin_kinematics.description.parameters import resolve_parameters
from fin_kinematics.fin import Fin
from fin_kinematics.search.backends import DaskCluster, LocalProcesses
from fin_kinematics.search.candidate import FinProblem
from fin_kinematics.search.engine import run_search
from fin_kinematics.search.space import read_space

XACRO_ARGS = ("l0", "L1", "L2", "L5", "H3", "tip_chord", "ball_mount_angle")


def _least_ms(f, items) -> tuple[float, float]:
    """The least wall time and the least process CPU time of ``f(item)`` over the items [ms]:
    on a shared machine the ones least disturbed by other work (each item is a different
    variant, so no call repeats another)."""
    wall, cpu = [], []
    for it in items:
        t, c = time.perf_counter(), time.process_time()
        f(it)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return 1e3 * min(wall), 1e3 * min(cpu)


def build_speed(n: int, rng) -> dict:
    """The four ways of building each of ``n`` variants, interleaved variant by variant (each
    sees the same machine), the least time of each [ms]."""
    space = read_space()
    vs = [v for v in space.variables if v.name in XACRO_ARGS]
    draws = [{v.name: float(rng.uniform(v.lower, v.upper)) for v in vs} for _ in range(n)]
    fk.load(**draws[0])
    Fin.from_parameters(draws[0])
    from fin_kinematics.description import meshes

    def cold(d):
        for f in (meshes._tube, meshes._box_of, meshes._sphere, meshes._tip_plate_of,
                  meshes._foil_of, meshes._sheet_solids, meshes._tube_section,
                  meshes._loop_moments, meshes._foil_section):
            f.cache_clear()
        Fin.from_parameters(d)

    ways = {"load": lambda d: fk.load(**d),
            "render": lambda d: Fin(render_variant(resolve_parameters(d))),
            "cold": cold, "direct": Fin.from_parameters}
    times = {k: [] for k in ways}
    cpu = {k: [] for k in ways}
    for d in draws:
        for k, f in ways.items():
            t, c = time.perf_counter(), time.process_time()
            f({key: v * (1 + 1e-6) for key, v in d.items()} if k == "direct" else d)
            times[k].append(time.perf_counter() - t)
            cpu[k].append(time.process_time() - c)
    best = {k: 1e3 * min(v) for k, v in times.items()}
    best_cpu = {k: 1e3 * min(v) for k, v in cpu.items()}
    return {"load_ms": best["load"], "render_with_inertials_ms": best["render"],
            "direct_cold_ms": best["cold"], "direct_ms": best["direct"],
            "speedup_vs_load": best["load"] / best["direct"],
            "speedup_vs_load_cold": best["load"] / best["cold"],
            "speedup_vs_render": best["render"] / best["direct"],
            "load_cpu_ms": best_cpu["load"], "direct_cpu_ms": best_cpu["direct"],
            "speedup_vs_load_cpu": best_cpu["load"] / best_cpu["direct"]}


def candidate_speed(n: int, rng) -> dict:
    problem = FinProblem(read_space(), ("water_force_per_W", "torque_peak"))
    lo, hi = problem.bounds
    xs = [rng.uniform(lo, hi) for _ in range(n + 1)]
    problem.evaluate(xs[0])
    from fin_kinematics.search import candidate as c
    from fin_kinematics.dynamics.cycles import cpg_cycles
    from fin_kinematics.dynamics.inverse_dynamics import FinDynamics
    from fin_kinematics.dynamics.power import power_report
    from fin_kinematics.trajectory import solve_trajectory
    parts = {"build": [], "limits over the cycle": [], "dynamics with water": []}
    for x in xs[1:]:
        design, gait = problem.si(x)
        t0 = time.perf_counter()
        fin = Fin.from_parameters(design)
        t1 = time.perf_counter()
        motion = cpg_cycles(gait["f"], gait["alpha_max"], gait["beta_max"], cycles=1,
                            samples_per_cycle=problem.space.samples)
        traj = solve_trajectory(fin, motion, gait["k"], check_limits=False)
        t2 = time.perf_counter()
        power_report(FinDynamics(fin), traj, c._servos())
        t3 = time.perf_counter()
        for k, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2)):
            parts[k].append(dt)
    total, total_cpu = _least_ms(problem.evaluate, [x * (1 + 1e-6) for x in xs[1:]])
    return {"candidate_ms": total, "candidate_cpu_ms": total_cpu,
            **{f"{k}_ms": 1e3 * min(v) for k, v in parts.items()}}


def transport_speed(n: int, rng, plain_ms: float) -> dict:
    """``n`` candidates of the default space with the cost of transport as an objective, drawn
    until ``n`` of them swim (a candidate that breaks a limit of its cycle is not swum): each
    one's wall and CPU time and gait frequency, and the least against the plain candidate."""
    from fin_kinematics.cli.search import swim_objectives
    problem = FinProblem(read_space(), ("thrust_per_W", "cost_of_transport"), swim_objectives())
    lo, hi = problem.bounds
    cot = problem.objective_columns.index(
        next(c for c in problem.objective_columns if c.startswith("cost_of_transport")))
    rows = []
    for _ in range(40 * n):
        if len(rows) == n:
            break
        x = rng.uniform(lo, hi)
        t, c = time.perf_counter(), time.process_time()
        F, _, status = problem.evaluate(x)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        if status == "ok" and np.isfinite(F[cot]):
            rows.append({"f_Hz": problem.si(x)[1]["f"], "ms": 1e3 * wall, "cpu_ms": 1e3 * cpu})
    least = min((r["ms"] for r in rows), default=float("nan"))
    return {"swum": rows, "least_ms": least, "over_plain": least / plain_ms}


def _burn(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def machine_parallelism(tasks: int = 8, n: int = 1_500_000) -> float:
    """What the machine gives two processes: the rate of a pure-Python CPU loop on 2 worker
    processes over its rate on 1 (2.0 on two idle cores; less when other work, or the
    scheduler's per-session groups, hold the cores)."""
    from joblib.externals.loky import get_reusable_executor
    rates = []
    for w in (1, 2):
        ex = get_reusable_executor(max_workers=w)
        list(ex.map(_burn, [10] * (2 * w)))
        t = time.perf_counter()
        list(ex.map(_burn, [n] * tasks))
        rates.append(tasks / (time.perf_counter() - t))
    return rates[1] / rates[0]


def throughput(budget: int) -> dict:
    problem = FinProblem(read_space(), ("water_force_per_W", "torque_peak"))
    out = {}

    def rate(backend, name):
        if hasattr(backend, "warm"):
            backend.warm()
        with tempfile.TemporaryDirectory() as tmp:
            # warm the workers (imports, the template tree) outside the timing
            run_search(problem, budget=4 * backend.workers, out=Path(tmp) / "warm",
                       backend=backend, seed=99, pop_size=4 * backend.workers, batch_size=1)
            t = time.perf_counter()
            run_search(problem, budget=budget, out=Path(tmp) / "run", backend=backend, seed=1,
                       pop_size=budget // 2, batch_size=2)
            out[name] = budget / (time.perf_counter() - t)

    for w in (1, 2):
        b = LocalProcesses(w)
        rate(b, f"local_{w}")
    import distributed
    for w in (1, 2):
        with distributed.LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                      host="127.0.0.1", dashboard_address=None) as cl, \
                distributed.Client(cl) as client:
            rate(DaskCluster(client), f"dask_{w}")
    out["machine_2_over_1"] = machine_parallelism()
    out["efficiency_local"] = out["local_2"] / out["local_1"]
    out["efficiency_dask"] = out["dask_2"] / out["dask_1"]
    return out


_ENGINE_RUN = """
import json, resource, sys, tempfile, time
from pathlib import Path
from fin_kinematics.search.backends import InProcess
from fin_kinematics.search.engine import run_search
from fin_kinematics.search.problems import KnownFront
def rss_MB():  # the memory the process holds now (not its peak)
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
n = int(sys.argv[1])
before = rss_MB()
with tempfile.TemporaryDirectory() as tmp:
    t = time.perf_counter()
    result = run_search(KnownFront(), budget=n, out=Path(tmp), backend=InProcess(), seed=0,
                        pop_size=100)
    s = time.perf_counter() - t
    held = rss_MB()  # with the search's result (every row) still held
    log_kB = (Path(tmp) / "results.csv").stat().st_size / 1024
print(json.dumps({"budget": n, "s": s, "rss_MB": held, "rss_growth_MB": held - before,
                  "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "rows": len(result.rows), "log_kB": log_kB}))
"""


def _fresh_runs(script: str, sizes) -> list[dict]:
    """``script`` run in a fresh Python process per size (its own peak memory): the JSON each
    prints last."""
    import subprocess
    rows = []
    for n in sizes:
        out = subprocess.run([sys.executable, "-c", script, str(n)], capture_output=True,
                             text=True, check=True)
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    return rows


def _line(rows, xkey: str, keys) -> dict:
    """Least-squares lines ``a + b x`` of ``keys`` over ``rows`` and their worst residual."""
    x = np.array([r[xkey] for r in rows], dtype=float)
    fit = {}
    for key in keys:
        y = np.array([r[key] for r in rows], dtype=float)
        b, a = np.polyfit(x, y, 1)
        fit[key] = {"a": float(a), "b_per_candidate": float(b),
                    "worst_relative_residual": float(np.abs((y - (a + b * x)) / y).max())}
    return fit


def engine_growth(budgets=(500, 2000, 8000)) -> dict:
    """The engine alone (the known-front problem) at growing budgets, each in a fresh process:
    time, peak RSS and the log's size; their lines through all budgets but the largest, and what
    those lines foretell at the largest against what it measured."""
    rows = _fresh_runs(_ENGINE_RUN, budgets)
    res = {"rows": rows}
    if len(rows) >= 3:
        fit = _line(rows[:-1], "budget", ("s", "rss_MB"))
        last = rows[-1]
        res["fit_without_largest"] = fit
        res["largest_over_foretold"] = {
            k: last[k] / max(1e-12, f["a"] + f["b_per_candidate"] * last["budget"])
            for k, f in fit.items()}
    return res


_GROWTH_RUN = """
import json, resource, sys, tempfile, time
from pathlib import Path
from fin_kinematics.search.backends import InProcess
from fin_kinematics.search.candidate import FinProblem
from fin_kinematics.search.engine import run_search
from fin_kinematics.search.space import read_space
n = int(sys.argv[1])
problem = FinProblem(read_space(), ("thrust_per_W", "thrust"))
with tempfile.TemporaryDirectory() as tmp:
    run_search(problem, budget=8, out=Path(tmp) / "warm", backend=InProcess(), seed=9,
               pop_size=4)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    run_search(problem, budget=n, out=Path(tmp) / "run", backend=InProcess(), seed=0,
               pop_size=min(100, n))
    s = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"candidates": n, "s": s, "peak_rss_MB": rss / 1024,
                  "peak_rss_growth_MB": (rss - rss0) / 1024}))
"""


def fin_growth(sizes=(100, 400, 1600), target: int = 100_000) -> dict:
    """A search of real fin candidates (the default space, thrust_per_W and thrust, in one
    process) at growing budgets, each in a fresh process (its own peak memory): time and peak
    RSS, their least-squares lines a + b n, and those lines at ``target`` candidates."""
    rows = _fresh_runs(_GROWTH_RUN, sizes)
    fit = _line(rows, "candidates", ("s", "peak_rss_MB"))
    for f in fit.values():
        f[f"at_{target}"] = f["a"] + f["b_per_candidate"] * target
    return {"rows": rows, "fit": fit, "target": target}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", type=int, default=8)
    ap.add_argument("--candidates", type=int, default=8)
    ap.add_argument("--transport", type=int, default=3,
                    help="candidates that swim, with the cost of transport (0 skips them)")
    ap.add_argument("--budget", type=int, default=32)
    ap.add_argument("--engine-growth", default="500,2000,8000",
                    help="budgets of the engine alone ('' skips it)")
    ap.add_argument("--skip-scaling", action="store_true")
    ap.add_argument("--growth", default="100,400,1600",
                    help="budgets of real fin candidates for the growth fit ('' skips it)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    res = {"load_average_before": os.getloadavg()}
    res["build"] = build_speed(args.variants, rng)
    res["candidate"] = candidate_speed(args.candidates, rng)
    if args.transport:
        res["transport"] = transport_speed(args.transport, rng, res["candidate"]["candidate_ms"])
    if not args.skip_scaling:
        res["throughput_candidates_per_s"] = throughput(args.budget)
    if args.engine_growth:
        res["engine_growth"] = engine_growth(tuple(int(v) for v in
                                                   args.engine_growth.split(",")))
    if args.growth:
        res["fin_growth"] = fin_growth(tuple(int(v) for v in args.growth.split(",")))
    res["load_average_after"] = os.getloadavg()
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    b, c = res["build"], res["candidate"]
    print(f"load average {res['load_average_before'][0]:.2f} (before), "
          f"{res['load_average_after'][0]:.2f} (after) on {os.cpu_count()} cores")
    print(f"build a variant: fk.load {b['load_ms']:.1f} ms, xacro with its inertials "
          f"{b['render_with_inertials_ms']:.1f} ms, direct {b['direct_ms']:.2f} ms (cold solids "
          f"{b['direct_cold_ms']:.2f} ms): x{b['speedup_vs_load']:.1f} vs fk.load "
          f"(cold x{b['speedup_vs_load_cold']:.1f}; target x20), "
          f"x{b['speedup_vs_render']:.1f} vs the xacro with inertials; CPU time: fk.load "
          f"{b['load_cpu_ms']:.1f} ms, direct {b['direct_cpu_ms']:.2f} ms, "
          f"x{b['speedup_vs_load_cpu']:.1f}")
    print(f"one candidate: {c['candidate_ms']:.1f} ms wall, {c['candidate_cpu_ms']:.1f} ms CPU "
          f"(target 15) = build {c['build_ms']:.1f} + limits over the cycle "
          f"{c['limits over the cycle_ms']:.1f} + dynamics with water "
          f"{c['dynamics with water_ms']:.1f} (wall)")
    if "throughput_candidates_per_s" in res:
        t = res["throughput_candidates_per_s"]
        print(f"candidates/s: local 1 worker {t['local_1']:.1f}, 2 workers {t['local_2']:.1f} "
              f"(x{t['efficiency_local']:.2f}); LocalCluster 1 {t['dask_1']:.1f}, "
              f"2 {t['dask_2']:.1f} (x{t['efficiency_dask']:.2f}); target x1.7 idle; the "
              f"machine itself gives 2 processes x{t['machine_2_over_1']:.2f} of 1 (a pure CPU "
              f"loop)")
    if "transport" in res:
        t = res["transport"]
        for r in t["swum"]:
            print(f"a candidate with the cost of transport, f = {r['f_Hz']:.2f} Hz: "
                  f"{r['ms']:.0f} ms wall, {r['cpu_ms']:.0f} ms CPU")
        print(f"least with the cost of transport: x{t['over_plain']:.0f} the plain candidate")
    if "engine_growth" in res:
        g = res["engine_growth"]
        for r in g["rows"]:
            print(f"engine alone, {r['budget']} candidates: {r['s']:.2f} s "
                  f"({1e3 * r['s'] / r['budget']:.3f} ms each), RSS {r['rss_MB']:.0f} MB with "
                  f"its rows held (+{r['rss_growth_MB']:.1f} MB in the run, "
                  f"{1e3 * r['rss_growth_MB'] / r['budget']:.2f} kB a candidate; peak "
                  f"{r['peak_rss_MB']:.0f} MB), log {r['log_kB']:.0f} kB")
        if "fit_without_largest" in g:
            f, q = g["fit_without_largest"], g["largest_over_foretold"]
            print(f"lines through the smaller budgets: {f['s']['a']:.2f} s + "
                  f"{1e3 * f['s']['b_per_candidate']:.3f} ms x n, RSS {f['rss_MB']['a']:.0f} "
                  f"MB + {1e3 * f['rss_MB']['b_per_candidate']:.2f} kB x n; the "
                  f"largest budget measured x{q['s']:.2f} (time) and "
                  f"x{q['rss_MB']:.2f} (memory) what they foretell")
    if "fin_growth" in res:
        g = res["fin_growth"]
        for r in g["rows"]:
            print(f"fin candidates, {r['candidates']}: {r['s']:.1f} s, peak RSS "
                  f"{r['peak_rss_MB']:.0f} MB (+{r['peak_rss_growth_MB']:.1f} MB in the run)")
        ft, fm = g["fit"]["s"], g["fit"]["peak_rss_MB"]
        n = g["target"]
        print(f"fit: time {ft['a']:.2f} s + {1e3 * ft['b_per_candidate']:.2f} ms x n (worst "
              f"residual {100 * ft['worst_relative_residual']:.0f} %), at {n}: "
              f"{ft[f'at_{n}'] / 3600:.2f} h on one core; peak RSS {fm['a']:.0f} MB + "
              f"{1e3 * fm['b_per_candidate']:.1f} kB x n (worst residual "
              f"{100 * fm['worst_relative_residual']:.0f} %), at {n}: {fm[f'at_{n}']:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
