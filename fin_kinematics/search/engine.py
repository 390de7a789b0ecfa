"""NSGA-II (pymoo) over batches of candidates, with a results log that makes a search resumable.

Each generation, pymoo's NSGA-II asks for a population; its candidates not yet in the results
log are cut into batches and run on a backend (:mod:`.backends`); each batch's rows are appended
to ``results.csv`` (flushed, fsynced) as it arrives. The log's key is (generation, index in the
population): with the same seed, NSGA-II asks the same candidates, so an interrupted search run
again reads what was done, evaluates only what is missing, and ends with the same log and the
same front (a row whose candidate differs from the one asked raises: the log is another
search's). Floats are written with 17 significant digits (repr), so reading them back is exact.

Constraints are pymoo's ``g <= 0``; a candidate that cannot be built or closed has infinite
constraints (stored as ``inf``) and NaN objectives; a constraint not measured is NaN (see
:meth:`FinProblem.evaluate <.candidate.FinProblem.evaluate>`), never feasible. The front is taken over every feasible
candidate of the log: the non-dominated ones (objectives in their sense: "max" maximised).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import FinValueError
from .backends import batched

RESULTS = "results.csv"
#: pymoo's value for the objectives of a candidate that has none (it is infeasible anyway).
WORST = 1e30
KEY = ("generation", "index")


@dataclass
class SearchResult:
    """What a search did: rows of the log (dicts of floats and the status), the front's rows,
    how many candidates were evaluated now and read from the log."""

    rows: list[dict]
    front: list[dict]
    evaluated: int
    reused: int
    columns: list[str] = field(default_factory=list)


def columns(problem) -> list[str]:
    return [*KEY, *problem.variable_columns, *problem.objective_columns,
            *problem.constraint_columns, "status"]


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    return repr(float(v))


def read_results(path: Path, problem) -> dict[tuple[int, int], dict]:
    """The rows of a results log, by key; a log of another search raises."""
    cols = columns(problem)
    out = {}
    if not path.exists():
        return out
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            return out
        if header != cols:
            raise FinValueError(f"{path}: its columns are another search's ({', '.join(header[:6])}"
                                f", ...): give another --out, or the same space and objectives")
        for line in reader:
            if len(line) != len(cols):
                continue  # a row cut by an interruption: evaluated again
            row = {c: (v if c == "status" else float(v)) for c, v in zip(cols, line)}
            row["generation"], row["index"] = int(row["generation"]), int(row["index"])
            out[(row["generation"], row["index"])] = row
    return out


class ResultsLog:
    """Append-only CSV of evaluated candidates."""

    def __init__(self, path: Path, problem):
        self.path, self.cols = path, columns(problem)
        new = not path.exists() or path.stat().st_size == 0
        if not new:
            with open(path, "rb") as f:  # an interrupted write may leave a partial last line
                f.seek(0, os.SEEK_END)
                size = f.tell()
                f.seek(max(0, size - 1))
                if f.read(1) != b"\n":
                    f.seek(0)
                    data = f.read()
                    cut = data.rfind(b"\n") + 1
                    with open(path, "r+b") as g:
                        g.truncate(cut)
        self.file = open(path, "a", newline="")
        self.writer = csv.writer(self.file, lineterminator="\n")
        if new:
            self.writer.writerow(self.cols)
            self._sync()

    def append(self, rows: list[dict]) -> None:
        for r in rows:
            self.writer.writerow([_fmt(r[c]) for c in self.cols])
        self._sync()

    def _sync(self) -> None:
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self) -> None:
        self.file.close()


def _minimised(problem, F) -> list[float]:
    return [WORST if not math.isfinite(f) else (-f if s == "max" else f)
            for f, s in zip(F, problem.senses)]


def _violation(g: float) -> float:
    """pymoo's value of a constraint: capped at :data:`WORST`; a constraint not measured (NaN:
    the candidate breaks another limit, which ranks it) counts as met."""
    return 0.0 if math.isnan(g) else min(g, WORST)


def non_dominated(F: np.ndarray) -> list[int]:
    """Indices of the rows of F (n, m; minimised) that no other row dominates (<= in every
    column, < in one): for m = 2 by one sort and a sweep (n log n), else pymoo's sorting."""
    n, m = F.shape
    if m == 1:
        best = F[:, 0].min()
        return [i for i in range(n) if F[i, 0] == best]
    if m == 2:
        order = np.lexsort((F[:, 1], F[:, 0]))  # by f1, then f2
        keep, low = [], math.inf
        i = 0
        while i < n:  # rows of equal f1: only those with the least f2 can survive
            j = i
            f1 = F[order[i], 0]
            while j < n and F[order[j], 0] == f1:
                j += 1
            f2 = F[order[i], 1]  # the least f2 among them
            if f2 < low:
                keep += [int(k) for k in order[i:j] if F[k, 1] == f2]
                low = f2
            i = j
        return sorted(keep)
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting
    return sorted(int(i) for i in NonDominatedSorting().do(F, only_non_dominated_front=True))


def front_rows(rows: list[dict], problem) -> list[dict]:
    """The feasible, non-dominated rows, sorted by generation and index."""
    ocols, gcols = problem.objective_columns, problem.constraint_columns
    feasible = [r for r in rows if r["status"] == "ok" and all(r[g] <= 0.0 for g in gcols)
                and all(math.isfinite(r[o]) for o in ocols)]
    if not feasible:
        return []
    F = np.array([_minimised(problem, [r[o] for o in ocols]) for r in feasible])
    keep = [feasible[i] for i in non_dominated(F)]
    # duplicates of one point: keep the first evaluated
    seen, out = set(), []
    for r in sorted(keep, key=lambda r: (r["generation"], r["index"])):
        sig = tuple(r[o] for o in ocols) + tuple(r[c] for c in problem.variable_columns)
        if sig not in seen:
            seen.add(sig)
            out.append(r)
    return out


def run_search(problem, *, budget: int, out: Path, backend, seed: int = 0,
               pop_size: int | None = None, batch_size: int | None = None,
               on_batch=None) -> SearchResult:
    """NSGA-II on ``problem`` for ``budget`` candidates (``budget // pop_size`` generations of
    ``pop_size``, default min(40, budget)), the log in ``out / results.csv`` (read first: a
    search resumes), batches of ``batch_size`` (default: a population over twice the
    workers) on ``backend``. ``on_batch(n_done)`` is called after each batch is logged."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 2:
        raise FinValueError(f"--budget = {budget!r} must be an integer >= 2")
    pop = pop_size or min(40, budget)
    generations = max(1, budget // pop)
    xl, xu = (np.array(b, dtype=float) for b in problem.bounds)
    n_obj, n_g = len(problem.objective_columns), len(problem.constraint_columns)
    pp = Problem(n_var=len(xl), n_obj=n_obj, n_ieq_constr=n_g, xl=xl, xu=xu)
    algorithm = NSGA2(pop_size=pop)
    algorithm.setup(pp, termination=("n_gen", generations), seed=seed, verbose=False)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / RESULTS
    done = read_results(path, problem)
    log = ResultsLog(path, problem)
    workers = getattr(backend, "workers", 1)
    size = batch_size or max(1, math.ceil(pop / (2 * workers)))
    vcols = problem.variable_columns
    ocols, gcols = problem.objective_columns, problem.constraint_columns
    evaluated = reused = 0
    rows: dict[tuple[int, int], dict] = {}
    try:
        gen = 0
        while algorithm.has_next():
            population = algorithm.ask()
            X = population.get("X")
            todo = []
            for i, x in enumerate(X):
                key = (gen, i)
                row = done.get(key)
                if row is not None:
                    if [row[c] for c in vcols] != [float(v) for v in x]:
                        raise FinValueError(f"{path}: row {key} holds another candidate than "
                                            f"this search asks (another seed or space): give "
                                            f"another --out")
                    rows[key] = row
                    reused += 1
                else:
                    todo.append((key, [float(v) for v in x]))
            for result in backend.run(problem, batched(todo, size)):
                new = []
                for key, F, G, status in result:
                    row = {"generation": key[0], "index": key[1]}
                    row.update(zip(vcols, X[key[1]].tolist()))
                    row.update(zip(ocols, F))
                    row.update(zip(gcols, G))
                    row["status"] = status
                    rows[key] = row
                    new.append(row)
                log.append(new)
                evaluated += len(new)
                if on_batch is not None:
                    on_batch(evaluated + reused)
            F = np.array([_minimised(problem, [rows[(gen, i)][o] for o in ocols])
                          for i in range(len(X))])
            G = np.array([[_violation(rows[(gen, i)][g]) for g in gcols] for i in range(len(X))])
            static = StaticProblem(pp, F=F, G=G)
            Evaluator().eval(static, population)
            algorithm.tell(infills=population)
            gen += 1
    finally:
        log.close()
    ordered = [rows[k] for k in sorted(rows)]
    return SearchResult(ordered, front_rows(ordered, problem), evaluated, reused,
                        columns(problem))


def write_front(path: Path, result: SearchResult, problem) -> Path:
    """``front.csv``: one row per candidate on the front, its variables and objectives (and
    its key), sorted by generation and index; floats with 17 significant digits."""
    cols = [*KEY, *problem.variable_columns, *problem.objective_columns]
    tmp = Path(path).with_name(f".{Path(path).name}.partial")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for r in result.front:
            w.writerow([_fmt(r[c]) if c not in KEY else str(r[c]) for c in cols])
    os.replace(tmp, path)
    return Path(path)
