"""A swimming run on disk: the body's trajectory as CSV and its plots as PNG (Agg, no pyplot).

- ``trajectory.csv``: one row per step: t_s; position x_m, y_m, z_m (world, z up); orientation
  qx, qy, qz, qw (body to world) and roll_deg, pitch_deg, yaw_deg; body-axes velocities u_m_s,
  v_m_s, w_m_s, p_deg_s, q_deg_s, r_deg_s; world velocity vx_m_s, vy_m_s, vz_m_s; each servo's
  torque ``<side>_<servo>_Nm``; servo_power_W (mechanical) and electrical_W;
- ``path.png``: the path seen from above (x, y) and from the side (x, z) [m];
- ``speed.png``: the surge speed and the horizontal speed over time [m/s].

``swim --out`` also writes ``swim.html``, the run as a meshcat animation
(:mod:`fin_kinematics.viz.swim_animation`, made by the command: this layer draws no scene).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .swimmer import SwimRun
from .water import SIDES

SERVOS = ("theta_1", "theta_5", "psi")


def write_csv(run: SwimRun, electrical: np.ndarray, path: str | Path) -> Path:
    """The run's rows (see the module's text) into ``path``."""
    path = Path(path)
    deg = math.degrees(1.0)
    cols = {"t_s": run.t}
    for i, n in enumerate("xyz"):
        cols[f"{n}_m"] = run.position[:, i]
    for i, n in enumerate(("qx", "qy", "qz", "qw")):
        cols[n] = run.orientation[:, i]
    for i, n in enumerate(("roll", "pitch", "yaw")):
        cols[f"{n}_deg"] = run.rpy[:, i] * deg
    for i, n in enumerate("uvw"):
        cols[f"{n}_m_s"] = run.velocity[:, i]
    for i, n in enumerate("pqr"):
        cols[f"{n}_deg_s"] = run.velocity[:, 3 + i] * deg
    for i, n in enumerate(("vx", "vy", "vz")):
        cols[f"{n}_m_s"] = run.world_velocity[:, i]
    for s in SIDES:
        for i, n in enumerate(SERVOS):
            cols[f"{s}_{n}_Nm"] = run.tau[s][:, i]
    cols["servo_power_W"] = run.servo_power
    cols["electrical_W"] = electrical
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row in zip(*cols.values()):
            w.writerow(f"{x:.9g}" for x in row)
    return path


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def plot_path(run: SwimRun, path: str | Path, title: str = "", dpi: int = 110) -> Path:
    """The path from above and from the side (see the module's text)."""
    fig = _figure((11, 4.2))
    fig.suptitle(title or "the manta's path", fontsize=11)
    top, side = fig.subplots(1, 2)
    p = run.position
    for ax, j, label in ((top, 1, "y [m] (to the left)"), (side, 2, "z [m] (up)")):
        ax.plot(p[:, 0], p[:, j], color="#1f5fa8", lw=1.4)
        ax.plot(p[0, 0], p[0, j], "o", color="#333333", ms=4, label="start")
        ax.set_xlabel("x [m] (forward at the start)")
        ax.set_ylabel(label)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    top.set_title("from above", fontsize=10)
    side.set_title("from the side", fontsize=10)
    top.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return Path(path)


def plot_speed(run: SwimRun, path: str | Path, title: str = "", dpi: int = 110) -> Path:
    """Surge and horizontal speed over time."""
    fig = _figure((8, 3.6))
    ax = fig.subplots()
    ax.plot(run.t, run.velocity[:, 0], lw=1.2, color="#1f5fa8", label="surge u (body x)")
    ax.plot(run.t, np.linalg.norm(run.world_velocity[:, :2], axis=1), lw=1.0, color="#d95f02",
            ls="--", label="horizontal speed")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title(title or "the manta's speed", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return Path(path)
