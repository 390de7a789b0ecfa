"""The manta robot in the viewer: ``--robot`` on ``animate``, ``view`` and ``snapshot`` draws the
hull and both fins, each loop closed at every keyframe, and the documentation's picture is current."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fin_kinematics as fk

from viz_support import (animation_keyframes, ctrl_c, page_commands, picture_difference,
                         require_chromium, running_view)

ROOT = Path(__file__).resolve().parents[1]
ROBOT_PNG = ROOT / "docs" / "img" / "manta.png"
#: The command that makes ROBOT_PNG (docs/simulate.md documents the same).
ROBOT_COMMAND = ("snapshot", "--robot", "--scenario", "2", "--time", "1.0", "--out")


def run(*args):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", *args], capture_output=True,
                          text=True, timeout=180)


def _ball_gaps(robot, frames, prefix):
    """|r_n - r_m| at every keyframe, from the connector's and the rear link's placements."""
    fin = robot.left if prefix == "left_" else robot.right
    con = frames[f"/meshcat/manta/{prefix}connector_0"]
    rear = frames[f"/meshcat/manta/{prefix}rear_link_0"]
    n, m = np.append(fin.ball.p_bq, 1.0), np.append(fin.ball.p_ap, 1.0)
    return [float(np.linalg.norm((a @ n - b @ m)[:3])) for (_, a), (_, b) in zip(con, rear)]


@pytest.mark.slow
def test_animate_robot_moves_both_fins_with_their_loops_closed(tmp_path):
    out = run("animate", "--robot", "--scenario", "2", "--phase", "90", "--amplitude", "1", "0.6",
              "--fps", "10", "--out", str(tmp_path / "manta.html"))
    assert out.returncode == 0, out.stderr
    assert "manta, scenario 2 (phase 90 deg, amplitude 1 / 0.6)" in out.stdout
    cmds = page_commands((tmp_path / "manta.html").read_text())
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert "/meshcat/manta/base_link_0" in objects  # the hull
    assert {"/meshcat/manta/tip_trace", "/meshcat/manta/tip_trace_2"} <= objects
    frames = animation_keyframes(cmds)
    robot = fk.load_robot()
    for prefix in ("left_", "right_"):
        gaps = _ball_gaps(robot, frames, prefix)
        assert len(gaps) == 67 and max(gaps) < 1e-9, prefix
    # the right fin flaps less and later: its tip plate's height differs from the mirror image
    left = np.array([T[2, 3] for _, T in frames["/meshcat/manta/left_compliant_3_0"]])
    right = np.array([T[2, 3] for _, T in frames["/meshcat/manta/right_compliant_3_0"]])
    assert np.ptp(right) < 0.8 * np.ptp(left)


@pytest.mark.parametrize("args, message", [
    (("--robot", "--compare"), "--compare goes without it"),
    (("--robot", "--amplitude", "1", "2"), "--amplitude right 2 must lie in [0, 1]"),
    (("--phase", "30"), "--phase and --amplitude go with --robot"),
    (("--robot", "--alpha", "20", "--beta", "5", "--phase", "30"), "one state has no cycle"),
])
def test_bad_robot_arguments_exit_2_with_one_line(args, message, tmp_path):
    out = run("animate", *args, "--out", str(tmp_path / "x.html"))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], out.stderr
    assert not (tmp_path / "x.html").exists()


def test_view_robot_serves_both_fins_and_stops_on_ctrl_c():
    with running_view("--robot", "--port", "0") as (p, _):
        assert "showing manta, scenario 2" in p.stdout.readline()
        assert p.stdout.readline().strip() == "Ctrl-C to stop"
        _, err = ctrl_c(p)
    assert p.returncode == 130, err  # as every command stopped by Ctrl-C
    assert err.strip() == "fin-kinematics view: interrupted"


@pytest.mark.slow
@pytest.mark.browser
def test_the_robot_picture_is_what_its_command_draws(tmp_path):
    require_chromium()
    assert ROBOT_PNG.is_file(), f"{ROBOT_PNG} is missing"
    out = run(*ROBOT_COMMAND, str(tmp_path / "manta.png"))
    assert out.returncode == 0, out.stderr
    differ = picture_difference(tmp_path / "manta.png", ROBOT_PNG)
    assert differ < 0.01, ("docs/img/manta.png is out of date: regenerate it with "
                           "fin-kinematics " + " ".join(ROBOT_COMMAND) + " docs/img/manta.png")
