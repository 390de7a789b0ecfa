"""``fin-kinematics search``: NSGA-II over design and gait, on local processes or a Dask
cluster; the front, its plot, the winners as URDF and MJCF, and a report in --out."""

from __future__ import annotations

import os
import time


def register(sub) -> None:
    p = sub.add_parser(
        "search", help="search designs and gaits for a Pareto front (NSGA-II)",
        description="Search the design and gait variables of a space file (TOML; default: the "
                    "packaged one) with NSGA-II for the objectives given, every limit a "
                    "constraint. Every evaluated candidate is appended to DIR/results.csv as it "
                    "arrives: running the same command again resumes. Writes DIR/front.csv, "
                    "DIR/pareto.png, DIR/report.md and the winners' URDF and MJCF in "
                    "DIR/best/.")
    p.add_argument("--space", metavar="SPACE.toml", help="the search space (default: the "
                   "packaged fin_kinematics/data/search_space.toml)")
    p.add_argument("--objectives", default="water_force_per_W,torque_peak", metavar="A,B",
                   help="comma-separated objective names (default: water_force_per_W,"
                        "torque_peak): P_plus, electrical, torque_peak, water_force, "
                        "water_force_per_W, thrust, thrust_per_W (one fin over one cycle, tens "
                        "of ms a candidate) and cost_of_transport (J per kg per m of the "
                        "two-fin robot swimming the candidate's gait for 2 periods from rest, "
                        "measured over the last: 1 to 2.5 s a candidate that swims, 80-150 "
                        "times a plain one; run only on candidates within every limit, a swim "
                        "that breaks a servo limit or makes no headway is infeasible); "
                        "see docs/search.md")
    p.add_argument("--budget", type=int, default=400, metavar="N",
                   help="candidates to evaluate (default 400)")
    p.add_argument("--pop", type=int, default=None, metavar="P",
                   help="population per generation (default min(40, budget))")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, metavar="W",
                   help="local worker processes (default: the CPU count; 1: in this process)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run on the Dask distributed cluster of this scheduler instead")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--no-winners", dest="winners", action="store_false",
                   help="skip the winners' URDF and MJCF")
    p.set_defaults(func=_search)


def _search(args) -> int:
    from ..errors import FinValueError
    from ..output import output_path
    from ..search.backends import backend
    from ..search.candidate import FinProblem
    from ..search.engine import RESULTS, read_results, run_search, write_front
    from ..search.objectives import objectives
    from ..search.report import paper_row, plot_front, write_report, write_winners
    from ..search.space import read_space

    start = time.perf_counter()
    out = output_path(args.out)
    if out.exists() and not out.is_dir():
        raise FinValueError(f"--out {args.out}: exists and is not a folder")
    space = read_space(args.space)
    extra = swim_objectives()
    chosen = objectives(args.objectives, extra)
    names = tuple(o.name for o in chosen)
    problem = FinProblem(space, names, tuple(o for o in extra if o in chosen))
    if args.budget < 2:
        raise FinValueError(f"--budget = {args.budget} must be >= 2")
    if args.pop is not None and not 4 <= args.pop <= args.budget:
        raise FinValueError(f"--pop = {args.pop} must lie in [4, --budget]")
    if not 0 <= args.seed < 2**32:
        raise FinValueError(f"--seed = {args.seed} must lie in [0, 2^32)")
    read_results(out / RESULTS, problem)  # a log of another search is refused before anything
    engine = backend(args.workers, args.scheduler)
    try:
        out.mkdir(parents=True, exist_ok=True)
        result = run_search(problem, budget=args.budget, out=out, backend=engine,
                            seed=args.seed, pop_size=args.pop)
    finally:
        engine.close()
    write_front(out / "front.csv", result, problem)
    paper = paper_row(problem)
    plot_front(out / "pareto.png", result, problem, paper if paper["status"] == "ok" else None)
    command = (f"fin-kinematics search --objectives {','.join(names)} --budget {args.budget} "
               f"--seed {args.seed}" + (f" --space {args.space}" if args.space else ""))
    write_report(out / "report.md", result, problem, paper, command, args.seed)
    if args.winners and result.front:
        write_winners(out / "best", result, problem)
    print(f"{len(result.rows)} candidates ({result.evaluated} evaluated now, {result.reused} "
          f"read from {RESULTS}), {len(result.front)} on the front "
          f"({time.perf_counter() - start:.1f} s); wrote {out}/front.csv, pareto.png, "
          f"report.md" + (", best/" if args.winners and result.front else ""))
    return 0


def swim_objectives() -> tuple:
    """The objectives a swim measures (:mod:`fin_kinematics.swim.transport`), which the search
    package, beside the swim in the layers, does not import: ``cost_of_transport``."""
    from ..search.objectives import Objective
    from ..swim.transport import CONSTRAINTS, PERIODS, RATE, measure
    return (Objective("cost_of_transport", "J/kg/m", "min",
                      f"the servos' electrical energy per kg and m of the two-fin robot swimming "
                      f"the candidate's gait ({PERIODS} periods from rest at {RATE:g} Hz, "
                      f"measured over the last)", measure, CONSTRAINTS),)
