"""Pictures of a page from headless Chromium (Debian's ``chromium``), with no network.

Chromium renders WebGL in software (SwiftShader), so this works on a machine without a GPU or a
display. For a page file, ``virtual_time`` [ms] lets the page's clock (and so meshcat's animation)
run that long before the picture is taken. A live viewer's page is driven over the DevTools
protocol instead (:mod:`.devtools`): the picture is taken once its scene has held still.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import FinError, FinValueError
from .devtools import DevToolsError, DevToolsTimeout, capture

#: Flags for a headless, offline, GPU-less Chromium. No host name resolves (only 127.0.0.1 is
#: reachable, for the live viewer): neither a page nor Chromium's own services reach the network.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync", "--disable-quic",
         "--hide-scrollbars", "--mute-audio",
         "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1")
CANDIDATES = ("chromium", "chromium-browser", "google-chrome")

#: A live meshcat page is drawn when its scene holds meshes and neither their number nor the
#: camera has changed over 10 frames and 0.3 s (the server sends the whole scene on connection).
MESHCAT_DRAWN = """new Promise((resolve) => {
  let last = "", since = performance.now(), frames = 0;
  function step() {
    let meshes = 0;
    viewer.scene.traverse((o) => { if (o.isMesh) meshes += 1; });
    const now = meshes + " " + viewer.camera.matrixWorld.elements.join(" ");
    if (meshes === 0 || now !== last) { last = now; since = performance.now(); frames = 0; }
    else { frames += 1; }
    if (frames >= 10 && performance.now() - since >= 300) { resolve(meshes); }
    else { requestAnimationFrame(step); }
  }
  requestAnimationFrame(step);
})"""


class BrowserError(FinError):
    """Chromium is missing or did not produce the picture."""


def find_chromium() -> str | None:
    """The Chromium executable: ``$FIN_CHROMIUM``, else the first of :data:`CANDIDATES` on the
    PATH, else None."""
    env = os.environ.get("FIN_CHROMIUM")
    if env:
        return env if Path(env).is_file() else None
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def check_size(size: object) -> tuple[int, int]:
    """(width, height) in pixels, each in [16, 4096]."""
    try:
        w, h = size  # type: ignore[misc]
    except (TypeError, ValueError):
        raise FinValueError(f"size = {size!r} must be (width, height) in pixels") from None
    for name, v in (("width", w), ("height", h)):
        if isinstance(v, bool) or not isinstance(v, int) or not 16 <= v <= 4096:
            raise FinValueError(f"{name} = {v!r} must be an integer in [16, 4096] pixels")
    return w, h


def complete_png(path: str | Path) -> bool:
    """Whether ``path`` holds a whole PNG: the signature first and the IEND chunk last."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
            fh.seek(0, 2)
            if fh.tell() < 20:
                return False
            fh.seek(-12, 2)
            tail = fh.read(12)
    except OSError:
        return False
    return head == b"\x89PNG\r\n\x1a\n" and tail[4:8] == b"IEND"


def screenshot(page: str | Path, out: str | Path, *, size: tuple[int, int] = (1200, 800),
               virtual_time: int = 1500, timeout: float = 90.0, extra_flags=()) -> Path:
    """Render ``page`` (an HTML file, or a live viewer's ``http://127.0.0.1:...`` address) in
    headless Chromium and write a PNG of ``size`` to ``out``.

    A live viewer's page is pictured once its scene has held still (:data:`MESHCAT_DRAWN`;
    ``virtual_time`` is not used). Raises :class:`BrowserError` when Chromium is missing, fails,
    or writes no picture (within ``timeout`` [s]). Headless Chromium may write a page file's
    picture and then not exit: a whole PNG (:func:`complete_png`) found when the time is up is
    the picture.
    """
    if isinstance(page, str) and page.startswith("http://127.0.0.1:"):
        target = page
    else:
        page = Path(page).resolve()
        if not page.is_file():
            raise FinValueError(f"page {str(page)!r} does not exist")
        target = page.as_uri()
    out = Path(out).resolve()
    w, h = check_size(size)
    if isinstance(virtual_time, bool) or not isinstance(virtual_time, int) or virtual_time < 0:
        raise FinValueError(f"virtual_time = {virtual_time!r} must be an integer >= 0 [ms]")
    exe = find_chromium()
    if exe is None:
        raise BrowserError("Chromium was not found: install Debian's chromium "
                           "(apt-get install chromium) or set FIN_CHROMIUM to its path")
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        out.unlink()
    with tempfile.TemporaryDirectory(prefix="fin-chromium-") as profile:
        flags = [*FLAGS, f"--user-data-dir={profile}", f"--window-size={w},{h}"]
        if target is page:  # a live viewer
            try:
                return capture(exe, [*flags, *extra_flags], page, out, (w, h), MESHCAT_DRAWN,
                               timeout)
            except DevToolsTimeout:
                raise BrowserError(f"Chromium took longer than {timeout:g} s on {page} and "
                                   f"wrote no picture") from None
            except DevToolsError as e:
                raise BrowserError(f"Chromium wrote no picture of {page}: {e}") from None
        cmd = [exe, *flags, f"--virtual-time-budget={virtual_time}", f"--screenshot={out}",
               *extra_flags, target]
        try:
            run = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True,
                                 timeout=timeout)
        except subprocess.TimeoutExpired:
            if complete_png(out):
                return out  # the picture is whole: Chromium wrote it, then did not exit
            raise BrowserError(f"Chromium took longer than {timeout:g} s on {page} and wrote no "
                               f"picture") from None
    if run.returncode != 0 or not out.is_file() or out.stat().st_size == 0:
        tail = run.stderr.decode("utf-8", "replace").strip().splitlines()[-3:]
        raise BrowserError(f"Chromium wrote no picture of {page} (status {run.returncode}): "
                           + " | ".join(tail))
    return out
