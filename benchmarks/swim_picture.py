"""The picture of the manta swimming (docs/img/swim.png): the last moment of a straight run.

    python benchmarks/swim_picture.py [--out docs/img/swim.png] [--duration 20]

The default gait of ``fin-kinematics swim`` (the CPG at 0.15 Hz, 60 deg flap, 25 deg pitch, k = 1,
both fins alike, 500 Hz) for three gait periods from rest; the still of its last keyframe
(:func:`fin_kinematics.viz.swim_animation.swim_scene` with ``at``: the robot there and its whole
trail, which rises and falls with the body's heave), rendered by headless Chromium at 1200 x 800.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from fin_kinematics.dynamics.cycles import cpg_cycles
from fin_kinematics.robot import load_robot
from fin_kinematics.swim.gait import Gait
from fin_kinematics.swim.swimmer import RATE, Swimmer
from fin_kinematics.viz.swim_animation import swim_scene

ROOT = Path(__file__).resolve().parents[1]
#: The run of the picture: the command's default gait, turning.
F, ALPHA_MAX, BETA_MAX = 0.15, 60.0, 25.0
SIZE = (1200, 800)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "docs" / "img" / "swim.png"))
    p.add_argument("--duration", type=float, default=20.0)
    args = p.parse_args(argv)
    robot = load_robot()
    swimmer = Swimmer(robot)
    motion = cpg_cycles(F, math.radians(ALPHA_MAX), math.radians(BETA_MAX), 1,
                        max(16, round(RATE / F)))
    run = swimmer.run(Gait(motion, 1.0), args.duration, RATE)
    scene = swim_scene(robot.left, run.t, run.position, run.orientation,
                       swimmer.robot_configurations(run), at=float(run.t[-1] - run.t[0]),
                       aspect=SIZE[0] / SIZE[1])
    out = scene.viewer.save_png(args.out, size=SIZE)
    print(f"wrote {out} ({out.stat().st_size / 1000:.0f} kB): {args.duration:g} s, "
          f"path {sum(1 for _ in scene.segments)} segments")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
