"""The viewer in a real browser: Debian's Chromium, headless, software WebGL, no name resolution
(:data:`fin_kinematics.viz.browser.FLAGS`: only 127.0.0.1 is reachable).

These tests skip when Chromium is missing, and fail instead when FIN_REQUIRE_BROWSER=1 (CI).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from fin_kinematics.viz import Viewer, screenshot

from viz_support import bbox, foreground, iou, picture_difference, require_chromium

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
README_PNG = ROOT / "docs" / "img" / "fin.png"
#: The command that makes README_PNG (README.md shows it; docs/viewer.md documents the command).
README_COMMAND = ("snapshot", "--scenario", "1", "--compare", "--time", "1.0", "--out")


@pytest.fixture(scope="session", autouse=True)
def chromium():
    return require_chromium()


def _png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", *args], capture_output=True,
                          text=True, timeout=180)


def _projected_box(viewer: Viewer, points: np.ndarray, w: int, h: int):
    px, depth = viewer.camera.project(points, w, h)
    assert np.all(depth > 0)
    return (int(np.floor(px[:, 0].min())), int(np.floor(px[:, 1].min())),
            int(np.ceil(px[:, 0].max())), int(np.ceil(px[:, 1].max())))


def _inside(mask: np.ndarray, box, pad: int = 0) -> np.ndarray:
    x0, y0, x1, y1 = box
    sel = np.zeros_like(mask)
    sel[max(0, y0 - pad):y1 + pad + 1, max(0, x0 - pad):x1 + pad + 1] = True
    return sel


def test_the_fin_is_drawn_where_the_camera_puts_it(fin, tmp_path):
    w, h = 900, 600
    v = Viewer()
    s = fin.inverse(np.radians(30), np.radians(20), 0.4)
    v.show(s, fin=fin)
    v.fit_camera(aspect=w / h)
    page = v.save_html(tmp_path / "still.html", controls=False)
    shot = _png(screenshot(page, tmp_path / "still.png", size=(w, h), virtual_time=500))
    assert shot.shape == (h, w, 3)
    mask = foreground(shot)
    expected = _projected_box(v, v.drawings["fin"].mesh_vertices(s.q), w, h)
    near = _inside(mask, expected, pad=3)
    share_in_box = mask[_inside(mask, expected)].mean()
    share_outside = (mask & ~near).sum() / mask.sum()
    overlap = iou(bbox(mask), expected)
    print(f"\nstill: fin pixels {mask.mean():.1%} of the picture, {share_in_box:.1%} of the "
          f"projected box; {share_outside:.2%} of them outside it; box IoU {overlap:.3f}")
    assert share_in_box > 0.15
    assert share_outside < 0.01
    assert overlap > 0.9


@pytest.mark.slow
def test_the_offline_animation_plays(tmp_path):
    """Pictures of the page at four moments over its 6.6 s motion: the fin is in each, and
    where it is changes. The moment the motion starts on Chromium's virtual clock varies from
    one load to the next (two pictures at the same virtual time differed by 1.5 to 2.3 % of
    their pixels), so no single pair is compared: across moments 1.5 s apart, spanning most of
    the cycle, the fin must move."""
    w, h = 900, 600
    page = tmp_path / "scenario2.html"
    out = _cli("animate", "--scenario", "2", "--out", str(page))
    assert out.returncode == 0, out.stderr
    moments = (1000, 2500, 4000, 5500)
    shots = [_png(screenshot(page, tmp_path / f"t{t}.png", size=(w, h), virtual_time=t))
             for t in moments]
    for shot in shots:
        assert foreground(shot).mean() > 0.03
    changes = []
    for i in range(len(shots)):
        for j in range(i + 1, len(shots)):
            changed = np.abs(shots[i].astype(int) - shots[j].astype(int)).max(axis=2) > 40
            # what changed is the fin moving, not the page: the control bar's side and the
            # bottom stay put
            assert not changed[:, :8].any() and not changed[-8:, :].any()
            changes.append(changed.mean())
    print(f"\nanimation: {', '.join(f'{c:.2%}' for c in changes)} of the pixels changed "
          f"between pairs of moments {moments} ms")
    assert max(changes) > 0.01


def test_the_live_viewer_draws_the_fin(fin, tmp_path):
    w, h = 900, 600
    with Viewer.live(port=0) as v:
        s = fin.inverse(np.radians(-20), np.radians(10), 1.0)
        v.show(s, fin=fin)
        v.fit_camera(aspect=w / h)
        shot = _png(screenshot(v.url, tmp_path / "live.png", size=(w, h), virtual_time=1500))
        expected = _projected_box(v, v.drawings["fin"].mesh_vertices(s.q), w, h)
    mask = foreground(shot)
    mask[:24] = False  # the rows of meshcat's control bar ("Open Controls", top right)
    share_in_box = mask[_inside(mask, expected)].mean()
    overlap = iou(bbox(mask), expected)
    print(f"\nlive: {share_in_box:.1%} of the projected box is fin; box IoU {overlap:.3f}")
    assert share_in_box > 0.15
    assert overlap > 0.9


@pytest.mark.slow
def test_snapshot_writes_the_picture(tmp_path):
    out = _cli("snapshot", "--alpha", "30", "--beta", "20", "--k", "0.4", "--size", "600x400",
               "--out", str(tmp_path / "s.png"), "--html", str(tmp_path / "s.html"))
    assert out.returncode == 0, out.stderr
    shot = _png(tmp_path / "s.png")
    assert shot.shape == (400, 600, 3)
    assert foreground(shot).mean() > 0.05
    assert (tmp_path / "s.html").stat().st_size > 100_000


@pytest.mark.slow
def test_the_readme_picture_is_what_its_command_draws(tmp_path):
    assert README_PNG.is_file(), f"{README_PNG} is missing"
    out = _cli(*README_COMMAND, str(tmp_path / "fin.png"))
    assert out.returncode == 0, out.stderr
    differ = picture_difference(tmp_path / "fin.png", README_PNG)
    print(f"\nREADME picture: {differ:.3%} of the pixels differ from a fresh rendering")
    assert differ < 0.01, ("docs/img/fin.png is out of date: regenerate it with "
                           "fin-kinematics " + " ".join(README_COMMAND) + " docs/img/fin.png")
    assert foreground(_png(README_PNG)).mean() > 0.03
