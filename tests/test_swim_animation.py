"""The manta swimming as a meshcat animation (``fin_kinematics.viz.swim_animation``) and the page
``swim --out`` writes: the keyed placements against the run and against Pinocchio's forward
kinematics of the floating robot, the trail against the run's path and the animation's clock,
the page's files, Ctrl-C, and the page in headless Chromium. Runs are short (2 s at 100 Hz)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pinocchio as pin
import pytest

import fin_kinematics as fk
from fin_kinematics.dynamics.cycles import cpg_cycles
from fin_kinematics.errors import FinValueError
from fin_kinematics.swim.gait import Gait
from fin_kinematics.swim.swimmer import Swimmer
from fin_kinematics.viz import screenshot
from fin_kinematics.viz.swim_animation import MAX_KEYFRAMES, grid_spacing, swim_keys, swim_scene

from viz_support import (animation_keyframes, foreground, page_commands, picture_difference,
                         require_chromium)

RATE = 100.0
DURATION = 2.0


@pytest.fixture(scope="module")
def robot():
    return fk.load_robot()


@pytest.fixture(scope="module")
def swimmer(robot):
    return Swimmer(robot)


@pytest.fixture(scope="module")
def run(swimmer):
    """A turning run (the right fin at half scale) whose gait repeats within it (0.6 Hz)."""
    motion = cpg_cycles(0.6, math.radians(30), math.radians(15), 1, round(RATE / 0.6))
    return swimmer.run(Gait(motion, k=0.4, scale=(1.0, 0.5)), DURATION, RATE)


@pytest.fixture(scope="module")
def scene(robot, swimmer, run):
    return swim_scene(robot.left, run.t, run.position, run.orientation,
                      swimmer.robot_configurations(run))


@pytest.fixture(scope="module")
def commands(scene):
    return scene.viewer.recorder.decoded()


def _visible_at(keys: list[dict], time: float) -> bool:
    """A discrete (boolean) track's value at ``time``: its last key at or before it."""
    shown = [k["value"] for k in keys if k["time"] <= time + 1e-12]
    return bool(shown[-1])


def test_the_run_turns_and_its_gait_repeats(run):
    """The case is not trivial: the body turns (the orientation moves) and the prescribed rows
    wrap (the gait's period is shorter than the run)."""
    assert run.fins.periodic and run.fins.q.shape[0] < len(run.t)
    assert abs(run.rpy[-1, 2]) > math.radians(1)
    assert np.ptp(run.position, axis=0).max() > 0.01


def test_keyframes_are_the_runs_own_samples_at_most_30_per_second(scene, run):
    keys = scene.keys
    assert keys[0] == 0 and keys[-1] == len(run.t) - 1
    span = run.t[-1] - run.t[0]
    n = math.floor(span * 30) + 1  # a grid of at most 30 per second, both ends
    assert len(keys) == n
    assert np.all(np.diff(run.t[keys]) >= span / (n - 1) - run.step - 1e-12)
    assert np.all(np.diff(run.t[keys]) >= 1 / 30 - run.step - 1e-12)
    # a long run is keyed more sparsely: at most MAX_KEYFRAMES
    long_t = np.arange(0, 3600.0 + 1e-9, 0.002)
    assert len(swim_keys(long_t)) <= MAX_KEYFRAMES


def test_the_keyed_base_placements_are_the_runs_position_and_orientation(commands, scene, run):
    base = animation_keyframes(commands)["/meshcat/manta"]
    assert len(base) == len(scene.keys)
    for (time, T), i in zip(base, scene.keys):
        assert time == pytest.approx(run.t[i] - run.t[0], abs=1e-12)
        x, y, z, w = run.orientation[i]
        R = pin.Quaternion(w, x, y, z).toRotationMatrix()
        assert np.abs(T[:3, 3] - run.position[i]).max() < 1e-12
        assert np.abs(T[:3, :3] - R).max() < 1e-12


def test_each_mesh_is_keyed_where_the_floating_robots_kinematics_put_it(commands, scene, run,
                                                                       robot, swimmer):
    """World placement of every mesh at every keyframe (the base's key times the mesh's key)
    against Pinocchio's forward kinematics of the free-flyer swimming model (no mimic joints,
    spins locked) at q = (position, orientation, the fins' prescribed joints)."""
    frames = animation_keyframes(commands)
    floating = swimmer.floating
    geom = pin.buildGeomFromUrdfString(floating, robot.urdf_xml, pin.GeometryType.VISUAL,
                                       package_dirs=[str(robot.urdf_path.parent)])
    gdata, data = pin.GeometryData(geom), floating.createData()
    names = [g.name for g in geom.geometryObjects]
    assert {f"/meshcat/manta/{n}" for n in names} <= set(frames)
    assert any(n.startswith("left_compliant") for n in names) and "base_link_0" in names
    worst = 0.0
    for k, i in enumerate(scene.keys):
        q = np.concatenate([run.position[i], run.orientation[i], run.fins.q[run.fins.row(i)]])
        pin.forwardKinematics(floating, data, q)
        pin.updateGeometryPlacements(floating, data, geom, gdata)
        base = frames["/meshcat/manta"][k][1]
        for j, n in enumerate(names):
            time, T = frames[f"/meshcat/manta/{n}"][k]
            assert time == pytest.approx(run.t[i] - run.t[0], abs=1e-12)
            worst = max(worst, float(np.abs(base @ T - gdata.oMg[j].homogeneous).max()))
    print(f"\nworst mesh placement difference {worst:.2e}")
    assert worst < 1e-9


def _ring_centres(command: dict) -> np.ndarray:
    """The centres of a tube's vertex rings (8 per point) from its set_object command."""
    pos = command["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    v = np.frombuffer(pos.data, dtype=np.float32).reshape(-1, 3).astype(float)
    return v.reshape(-1, 8, 3).mean(axis=1)


def test_the_trail_runs_through_the_runs_positions_at_the_keyframes(commands, scene, run):
    objects = {c["path"]: c for c in commands if c["type"] == "set_object"}
    segments = scene.segments
    assert len(segments) == len(scene.keys) - 1  # the body moves between every two keyframes
    ends = [(i0, i1) for _, i0, i1, _ in segments]
    assert [i0 for i0, _ in ends] == list(scene.keys[:-1])
    assert [i1 for _, i1 in ends] == list(scene.keys[1:])
    for path, i0, i1, _ in segments:
        centres = _ring_centres(objects[f"/meshcat/{path}"])
        assert np.abs(centres - run.position[[i0, i1]]).max() < 1e-6  # float32 vertices


def test_at_every_key_time_the_trail_shows_only_the_path_swum_so_far(commands, scene, run):
    tracks = {}
    for a in [c for c in commands if c["type"] == "set_animation"][0]["animations"]:
        for tr in a["clip"]["tracks"]:
            if tr["name"] == ".visible" and "/trail/" in a["path"]:
                tracks[a["path"]] = tr["keys"]
    assert len(tracks) == len(scene.segments)
    initial = {c["path"]: c["value"] for c in commands
               if c["type"] == "set_property" and c["property"] == "visible"}
    for path, _, _, _ in scene.segments:  # before the animation plays: no trail
        assert initial[f"/meshcat/{path}"] is False
    for i in scene.keys:
        now = float(run.t[i] - run.t[0])
        shown = {p for p, keys in tracks.items() if _visible_at(keys, now)}
        expected = {f"/meshcat/{p}" for p, _, i1, _ in scene.segments if i1 <= i}
        assert shown == expected, now
    # every track lasts the whole animation, so the clips loop together
    assert {keys[-1]["time"] for keys in tracks.values()} == {scene.duration}


def test_a_still_shows_the_robot_and_the_trail_up_to_its_moment(robot, swimmer, run):
    q = swimmer.robot_configurations(run)
    still = swim_scene(robot.left, run.t, run.position, run.orientation, q, at=1.0)
    cmds = still.viewer.recorder.decoded()
    assert still.animation is None and not any(c["type"] == "set_animation" for c in cmds)
    now = int(still.keys[np.argmin(np.abs(run.t[still.keys] - 1.0))])
    shown = {c["path"] for c in cmds if c["type"] == "set_property"
             and c["property"] == "visible" and c["value"] is True and "/trail/" in c["path"]}
    assert shown == {f"/meshcat/{p}" for p, _, i1, _ in still.segments if i1 <= now}
    assert 0 < len(shown) < len(still.segments)
    placed = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in cmds
              if c["type"] == "set_transform"}
    assert np.abs(placed["/meshcat/manta"][:3, 3] - run.position[now]).max() < 1e-6


def test_the_camera_frames_the_whole_path(scene, run):
    w, h = 1200, 800
    px, depth = scene.viewer.camera.project(run.position, w, h)
    assert np.all(depth > 0)
    assert px[:, 0].min() >= 0 and px[:, 0].max() <= w * (1 - 0.24)  # left of the key
    assert px[:, 1].min() >= 0 and px[:, 1].max() <= h


def test_grid_spacing_is_round_and_draws_at_most_20_cells():
    for span in (0.05, 0.3, 0.81, 2.0, 7.3, 140.0):
        s = grid_spacing(span)
        assert span / s <= 20 and span / s > 4
        assert s / 10 ** math.floor(math.log10(s)) in (1.0, 2.0, 5.0)


def test_bad_runs_are_refused(robot, run, swimmer):
    q = swimmer.robot_configurations(run)
    with pytest.raises(FinValueError, match="orientation"):
        swim_scene(robot.left, run.t, run.position, run.orientation[:, :3], q)
    with pytest.raises(FinValueError, match="q must be"):
        swim_scene(robot.left, run.t, run.position, run.orientation, q[:, :-1])
    with pytest.raises(FinValueError, match="unit quaternion"):
        swim_scene(robot.left, run.t, run.position, 2 * run.orientation, q)
    with pytest.raises(FinValueError, match=r"at = 5 s must lie in \[0, 1.99601\] s"):
        swim_scene(robot.left, run.t, run.position, run.orientation, q, at=5.0)


# -- the command ---------------------------------------------------------------------------------
ARGS = ("--f", "0.3", "--alpha-max", "30", "--beta-max", "15", "--k", "0.4", "--right-scale",
        "0.5", "--duration", "1", "--rate", "50")


def _swim(*args, umask=None):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", "swim", *args],
                          capture_output=True, text=True, timeout=300,
                          preexec_fn=(lambda: os.umask(umask)) if umask is not None else None)


@pytest.mark.parametrize("mask", [0o022, 0o027], ids=["umask022", "umask027"])
def test_swim_out_writes_the_page_with_the_modes_of_its_other_files(tmp_path, mask):
    out = tmp_path / "run"
    r = _swim(*ARGS, "--out", str(out), umask=mask)
    assert r.returncode == 0, r.stderr
    assert "swim.html" in r.stdout.splitlines()[-1]
    files = sorted(p.name for p in out.iterdir())
    assert files == ["path.png", "speed.png", "summary.json", "swim.html", "trajectory.csv"]
    modes = {p.name: p.stat().st_mode & 0o777 for p in out.iterdir()}
    assert set(modes.values()) == {0o666 & ~mask}
    page = (out / "swim.html").read_text(encoding="utf-8")
    assert "<script src" not in page and "<link" not in page  # everything inline
    frames = animation_keyframes(page_commands(page))
    rows = [[float(x) for x in r.split(",")] for r in
            (out / "trajectory.csv").read_text().splitlines()[1:]]
    span = rows[-1][0] - rows[0][0]
    assert len(frames["/meshcat/manta"]) == math.floor(span * 30) + 1  # 30 per second
    last = rows[-1][1:4]  # the run's last position
    assert np.abs(frames["/meshcat/manta"][-1][1][:3, 3] - last).max() < 1e-6


def test_ctrl_c_while_the_page_is_made_exits_130_and_writes_nothing(tmp_path):
    """A real SIGINT delivered inside the page's making (the process signals itself there)."""
    out = tmp_path / "run"
    code = textwrap.dedent(f"""
        import os, signal, sys
        import fin_kinematics.viz.swim_animation as sa
        made = sa.swim_scene
        def interrupted(*a, **k):
            os.kill(os.getpid(), signal.SIGINT)
            return made(*a, **k)
        sa.swim_scene = interrupted
        from fin_kinematics.cli import main
        sys.exit(main(["swim", *{list(ARGS)!r}, "--out", {str(out)!r}]))
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 130, r.stderr
    assert r.stderr.strip().splitlines()[-1] == "fin-kinematics swim: interrupted"
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.slow
@pytest.mark.browser
def test_the_page_plays_in_headless_chromium(tmp_path):
    require_chromium()
    from PIL import Image
    out = tmp_path / "run"
    r = _swim(*ARGS, "--out", str(out))
    assert r.returncode == 0, r.stderr
    png = screenshot(out / "swim.html", tmp_path / "swim.png", size=(900, 600),
                     virtual_time=1500)
    image = np.asarray(Image.open(png).convert("RGB"))
    drawn = foreground(image)
    print(f"\nswim.html: {drawn.mean():.1%} of the pixels differ from the background")
    assert drawn.mean() > 0.02  # the robot, the grid and the key, not a blank page


@pytest.mark.slow
@pytest.mark.browser
def test_a_still_late_in_the_run_shows_the_trail(robot, swimmer, run, tmp_path):
    require_chromium()
    from PIL import Image
    q = swimmer.robot_configurations(run)
    # the 2-s path is a few cm, inside the hull: drawn 0.6 m long, it leaves the robot behind
    path = run.position * (0.6 / np.linalg.norm(np.ptp(run.position, axis=0)))
    common = (robot.left, run.t, path, run.orientation, q)
    pictures = {}
    end = float(run.t[-1] - run.t[0])
    for at in (0.0, end):
        still = swim_scene(*common, at=at, trail_radius=0.006)
        png = still.viewer.save_png(tmp_path / f"at_{at:g}.png", size=(900, 600))
        pictures[at] = np.asarray(Image.open(png).convert("RGB")).astype(int)
    # the trail's red: the path drawn at the end, none at the start
    red = {at: int(((img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)).sum())
           for at, img in pictures.items()}
    print(f"\ntrail pixels: {red}")
    assert red[end] > 200 + red[0.0]


@pytest.mark.slow
@pytest.mark.browser
def test_the_swim_picture_is_what_its_generator_draws(tmp_path):
    """docs/img/swim.png is current: its generator's fresh picture matches it."""
    require_chromium()
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    committed = root / "docs" / "img" / "swim.png"
    assert committed.is_file() and committed.stat().st_size < 150_000
    r = subprocess.run([sys.executable, str(root / "benchmarks" / "swim_picture.py"), "--out",
                        str(tmp_path / "swim.png")], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    differ = picture_difference(tmp_path / "swim.png", committed)
    print(f"\nswim picture: {differ:.3%} of the pixels differ from a fresh rendering")
    assert differ < 0.01, ("docs/img/swim.png is out of date: regenerate it with "
                           "python benchmarks/swim_picture.py")
