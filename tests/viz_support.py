"""Helpers of the viewer's tests: decoding recorded scenes, the ball joint's gap from mesh
placements, listening sockets from /proc, background pixels of a screenshot, a running
``fin-kinematics view``."""

from __future__ import annotations

import base64
import json
import re
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import umsgpack
from meshcat import transformations as tf


def require_chromium() -> str:
    """Chromium's path; a test without it is skipped, or fails when FIN_REQUIRE_BROWSER=1 (CI)."""
    import os

    import pytest

    from fin_kinematics.viz import find_chromium
    path = find_chromium()
    if path is None:
        msg = "Chromium is not installed (apt-get install chromium)"
        if os.environ.get("FIN_REQUIRE_BROWSER") == "1":
            pytest.fail(f"{msg}, and FIN_REQUIRE_BROWSER=1")
        pytest.skip(msg)
    return path


def picture_difference(fresh, committed) -> float:
    """The share of pixels of two pictures (PNG files of one size) that differ by more than 40
    in some channel: a committed picture is current when a fresh rendering's share is < 1 %."""
    from PIL import Image

    now = np.asarray(Image.open(fresh).convert("RGB")).astype(int)
    old = np.asarray(Image.open(committed).convert("RGB")).astype(int)
    assert now.shape == old.shape, f"{fresh} is {now.shape}, {committed} {old.shape}"
    return float((np.abs(now - old).max(axis=2) > 40).mean())


def page_commands(html: str) -> list[dict]:
    """The meshcat commands a page replays, decoded from its embedded base64 list."""
    m = re.search(r"var commands = (\[.*?\]);", html, re.S)
    assert m, "the page holds no command list"
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(m.group(1))]


def animation_keyframes(commands: list[dict]) -> dict[str, list[tuple[float, np.ndarray]]]:
    """From a decoded set_animation command: per node path, [(time [s], 4x4 placement), ...]."""
    anims = [c for c in commands if c["type"] == "set_animation"]
    assert len(anims) == 1, f"expected one animation, found {len(anims)}"
    out = {}
    for a in anims[0]["animations"]:
        clip = a["clip"]
        tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
        if ".position" not in tracks:  # not a placement (e.g. a time stamp's .visible track)
            continue
        pos, quat = tracks[".position"], tracks[".quaternion"]
        assert [k["time"] for k in pos] == [k["time"] for k in quat]
        frames = []
        for p, q in zip(pos, quat):
            x, y, z, w = q["value"]  # three.js order
            T = tf.quaternion_matrix([w, x, y, z])
            T[:3, 3] = p["value"]
            frames.append((p["time"] / clip["fps"], T))
        out[a["path"]] = frames
    return out


def ball_offsets(fin) -> tuple[np.ndarray, np.ndarray]:
    """The ball joint's points n and m in the frames of the connector's and the rear link's
    meshes (constant: each is fixed to its link)."""
    from fin_kinematics.viz.fin_drawing import FinDrawing

    q = fin.configuration(0.3, 0.5, 0.1, 0.2, 0.01, 0.02, 0.1)  # any q: the offsets are fixed
    P = FinDrawing(fin, None).placements(q)
    n = fin.frame_position(q, "ball_n")
    m = fin.frame_position(q, "ball_m")
    Tc, Tr = P["fin/connector_0"], P["fin/rear_link_0"]
    return (np.linalg.solve(Tc, np.append(n, 1.0))[:3], np.linalg.solve(Tr, np.append(m, 1.0))[:3])


def ball_gap(connector: np.ndarray, rear_link: np.ndarray, offsets) -> float:
    """|r_n - r_m| [m] from the two meshes' placements (4x4)."""
    n = connector @ np.append(offsets[0], 1.0)
    m = rear_link @ np.append(offsets[1], 1.0)
    return float(np.linalg.norm(n[:3] - m[:3]))


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket process ``pid`` listens on, from /proc."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = fd.readlink().as_posix()
        except OSError:
            continue
        m = re.fullmatch(r"socket:\[(\d+)\]", target)
        if m:
            inodes.add(m.group(1))
    out = []
    for table, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        if not Path(table).exists():
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            local, state, inode = f[1], f[3], f[9]
            if state != "0A" or inode not in inodes:  # 0A: LISTEN
                continue
            hexaddr, hexport = local.split(":")
            out.append((_address(hexaddr, v6), int(hexport, 16)))
    return out


def _address(hexaddr: str, v6: bool) -> str:
    raw = bytes.fromhex(hexaddr)
    if not v6:
        return ".".join(str(b) for b in raw[::-1])
    words = [raw[i:i + 4][::-1] for i in range(0, 16, 4)]  # little-endian 32-bit words
    import ipaddress
    return str(ipaddress.IPv6Address(b"".join(words)))


def foreground(image: np.ndarray, edge: int = 8, tol: int = 14) -> np.ndarray:
    """Mask of pixels that differ from the background. The background (meshcat's vertical
    gradient) is taken row by row from the ``edge`` leftmost and rightmost columns."""
    img = image[..., :3].astype(int)
    sides = np.concatenate([img[:, :edge], img[:, -edge:]], axis=1)
    background = np.median(sides, axis=1)[:, None, :]
    return np.abs(img - background).max(axis=2) > tol


def bbox(mask: np.ndarray) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of a mask's True pixels (inclusive)."""
    ys, xs = np.nonzero(mask)
    return int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())


def iou(a, b) -> float:
    ix = max(0, min(a[2], b[2]) - max(a[0], b[0]) + 1)
    iy = max(0, min(a[3], b[3]) - max(a[1], b[1]) + 1)
    inter = ix * iy
    area = lambda r: (r[2] - r[0] + 1) * (r[3] - r[1] + 1)  # noqa: E731
    return inter / (area(a) + area(b) - inter)


def visibility_tracks(commands: list[dict]) -> dict[str, list[tuple[float, bool]]]:
    """From the set_animation command: per node path with a ``.visible`` track, its keys."""
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    out = {}
    for a in anim["animations"]:
        for track in a["clip"]["tracks"]:
            if track["name"] == ".visible":
                out[a["path"]] = [(k["time"] / a["clip"]["fps"], k["value"]) for k in track["keys"]]
    return out


#: The start of the line ``fin-kinematics view`` prints first: its URL.
VIEW_URL_PREFIX = "fin-kinematics view: http://127.0.0.1:"


def start_view(*args: str) -> subprocess.Popen:
    """``fin-kinematics view ARGS`` in a child process, its stdout and stderr piped (text)."""
    return subprocess.Popen([sys.executable, "-m", "fin_kinematics", "view", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@contextmanager
def running_view(*args: str):
    """``fin-kinematics view ARGS`` started and past its first line: yields (process, url).
    A first line that is not the URL fails the test with the viewer's stderr; a process still
    running on leaving is killed."""
    p = start_view(*args)
    try:
        first = p.stdout.readline()
        if not first.startswith(VIEW_URL_PREFIX):
            p.kill()
            _, err = p.communicate()
            raise AssertionError(f"first line {first!r}, expected the URL; stderr: {err}")
        yield p, first.split()[-1]
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()


def ctrl_c(p: subprocess.Popen) -> tuple[str, str]:
    """SIGINT to the viewer ``p``; (stdout, stderr) once it has ended (at most 30 s)."""
    p.send_signal(signal.SIGINT)
    return p.communicate(timeout=30)


@contextmanager
def default_port_turn(argv: list[str]):
    """Hold the machine-wide turn for the viewer's fixed default port while a ``view`` command
    without ``--port`` runs: tests in other processes (pytest-xdist workers, another pytest run)
    that start such a command wait for it instead of finding the port busy. Commands with their
    own ``--port`` need no turn."""
    import fcntl
    import tempfile

    from fin_kinematics.viz.server import DEFAULT_PORT
    if "--port" in argv or any(a.startswith("--port=") for a in argv):
        yield
        return
    lock = Path(tempfile.gettempdir()) / f"fin-kinematics-view-port-{DEFAULT_PORT}.lock"
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
