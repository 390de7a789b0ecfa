"""What a search leaves in its folder besides the log: the Pareto plot, the winners as URDF and
MJCF, and a short report of them beside the paper's design (report units: mm, deg)."""

from __future__ import annotations

import math
from pathlib import Path

from .candidate import FinProblem
from .engine import SearchResult

#: Winners written as URDF and MJCF: the best of each objective on the front.
WINNERS_PER_OBJECTIVE = 1


def plot_front(path: Path, result: SearchResult, problem, paper: dict | None = None,
               dpi: int = 90) -> Path:
    """Every feasible candidate (grey), the front (coloured) in the first two objectives, and
    the paper's design (a star) when given its objective values."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    ocols = problem.objective_columns
    a, b = ocols[0], ocols[1] if len(ocols) > 1 else ocols[0]
    fig = Figure(figsize=(6.0, 4.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    gcols = problem.constraint_columns
    ok = [r for r in result.rows if r["status"] == "ok" and all(math.isfinite(r[o]) for o in ocols)]
    feas = [r for r in ok if all(r[g] <= 0 for g in gcols)]
    bad = [r for r in ok if not all(r[g] <= 0 for g in gcols)]
    ax.scatter([r[a] for r in bad], [r[b] for r in bad], s=6, c="#e0b0b0",
               label=f"breaks a limit ({len(bad)})")
    ax.scatter([r[a] for r in feas], [r[b] for r in feas], s=6, c="#b0b0b0",
               label=f"within every limit ({len(feas)})")
    front = sorted(result.front, key=lambda r: r[a])
    ax.plot([r[a] for r in front], [r[b] for r in front], "o-", ms=4, c="#1f5fbf",
            label=f"Pareto front ({len(front)})")
    if paper is not None:
        ax.plot([paper[a]], [paper[b]], "*", ms=14, c="#d62728", label="the paper's design")
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return Path(path)


def winners(result: SearchResult, problem) -> list[tuple[str, dict]]:
    """(label, row) of the best front candidate per objective (distinct rows)."""
    out, seen = [], set()
    for col, sense in zip(problem.objective_columns, problem.senses):
        if not result.front:
            break
        pick = (max if sense == "max" else min)(result.front, key=lambda r: r[col])
        key = (pick["generation"], pick["index"])
        if key not in seen:
            seen.add(key)
            out.append((f"best_{col}", pick))
    return out


def _design_text(problem: FinProblem, row: dict) -> dict[str, str]:
    design, _ = problem.si([row[c] for c in problem.variable_columns])
    return {k: repr(v) for k, v in design.items()}


def write_winners(folder: Path, result: SearchResult, problem: FinProblem) -> list[Path]:
    """Each winner's URDF and MJCF (the xacro rendered with its parameters, with its meshes),
    in ``folder/<label>/``."""
    from ..description.generate import write_mjcf_variant, write_variant
    written = []
    for label, row in winners(result, problem):
        values = _design_text(problem, row)
        written += write_variant(values, folder / label / "fin.urdf")
        written += write_mjcf_variant(values, folder / label / "fin.xml", water=True)
    return written


def paper_row(problem: FinProblem, gait_of: dict | None = None) -> dict:
    """The paper's design (the defaults) with the space's fixed gait or the paper's (scenario
    2), or with the gait of the candidate row ``gait_of``, evaluated like a candidate:
    {column: value}."""
    from .space import PAPER_GAIT
    x = []
    from ..description.parameters import default_parameters
    defaults = default_parameters()
    gait = dict(PAPER_GAIT, **dict(problem.space.fixed_gait))
    for v, col in zip(problem.space.variables, problem.variable_columns):
        if v.kind == "gait" and gait_of is not None:
            x.append(gait_of[col])
            continue
        si = defaults[v.name] if v.kind == "design" else gait[v.name]
        x.append(min(max(si, v.lower), v.upper) / v.factor)
    F, G, status = problem.evaluate(x)
    row = dict(zip(problem.variable_columns, x))
    row.update(zip(problem.objective_columns, F))
    row.update(zip(problem.constraint_columns, G))
    row["status"] = status
    return row


def _beside(value: float, base: float) -> str:
    """How ``value`` compares with the paper's ``base``: the ratio where the base is positive
    (a ratio to zero or to a negative number, e.g. a thrust that is a drag, says nothing), else
    the difference."""
    if base > 0:
        return f" (×{value / base:.2f})"
    return f" ({value - base:+.4g})"


def write_report(path: Path, result: SearchResult, problem: FinProblem, paper: dict,
                 command: str, seed: int) -> Path:
    """``report.md``: the winners beside the paper's design: their variables, objectives (and
    the ratio to the paper's), and each limit's worst constraint value (<= 0: within)."""
    rows = [("the paper's design", paper)]
    gaits = any(v.kind == "gait" for v in problem.space.variables)
    for label, row in winners(result, problem):
        rows.append((label, row))
        if gaits:  # what the design adds beyond the gait: the paper's fin driven the same way
            rows.append((f"the paper's design, {label}'s gait", paper_row(problem, row)))
    head = "| | " + " | ".join(label for label, _ in rows) + " |"
    lines = [f"# Search: {len(result.rows)} candidates, {len(result.front)} on the front", "",
             f"`{command}` (seed {seed}). Variables in mm and deg; objectives in SI; a "
             f"constraint g <= 0 is within its limit (g = -(least margin)/scale; servos: "
             f"peak/limit - 1; nan: not measured, the candidate breaks another limit).", "", head, "|---" * (len(rows) + 1) + "|"]
    for c in problem.variable_columns:
        lines.append(f"| {c} | " + " | ".join(f"{r[c]:.4g}" for _, r in rows) + " |")
    for c in problem.objective_columns:
        base = paper[c]
        cells = []
        for label, r in rows:
            beside = "" if label == "the paper's design" else _beside(r[c], base)
            cells.append(f"{r[c]:.4g}{beside}")
        lines.append(f"| **{c}** | " + " | ".join(cells) + " |")
    for c in problem.constraint_columns:
        lines.append(f"| {c} | " + " | ".join(f"{r[c]:.3f}" for _, r in rows) + " |")
    feasible = all(paper[g] <= 0 for g in problem.constraint_columns)
    lines += ["", f"The paper's design is {'within' if feasible else 'outside'} every limit "
                  f"with its gait. Objectives beside the paper's design with its gait: "
                  f"(×ratio) where that is positive, else (+difference). Winners' URDF and "
                  f"MJCF: `best/<label>/`."]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)
