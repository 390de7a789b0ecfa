"""The screenshot's time guard, with a stand-in for Chromium (``FIN_CHROMIUM``): a browser that
writes its picture and then does not exit gives the picture; one that writes nothing (or half a
PNG) is an error naming the page and the time."""

import stat
import struct
import zlib

import pytest

from fin_kinematics.viz.browser import BrowserError, complete_png, screenshot


def _png_bytes() -> bytes:
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"\x00\xff\x00\x00"  # one red pixel, filter byte first
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def _executable(tmp_path, text: str) -> str:
    exe = tmp_path / "fake-chromium"
    exe.write_text(text)
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return str(exe)


def _browser(tmp_path, body: str) -> str:
    """A stand-in for Chromium: finds --screenshot=PATH among its arguments, runs ``body``."""
    return _executable(tmp_path, "#!/usr/bin/env python3\nimport sys, time\n"
                       "out = next(a.split('=', 1)[1] for a in sys.argv "
                       "if a.startswith('--screenshot='))\n" + body)


@pytest.fixture
def page(tmp_path):
    p = tmp_path / "page.html"
    p.write_text("<html><body>fin</body></html>")
    return p


def test_a_whole_png_is_recognised(tmp_path):
    whole = tmp_path / "a.png"
    whole.write_bytes(_png_bytes())
    half = tmp_path / "b.png"
    half.write_bytes(_png_bytes()[:-6])
    assert complete_png(whole) and not complete_png(half)
    assert not complete_png(tmp_path / "missing.png")


def test_a_browser_that_writes_the_picture_and_hangs_gives_the_picture(tmp_path, page,
                                                                       monkeypatch):
    png = _png_bytes()
    monkeypatch.setenv("FIN_CHROMIUM", _browser(
        tmp_path, f"open(out, 'wb').write({png!r})\ntime.sleep(60)\n"))
    out = screenshot(page, tmp_path / "shot.png", timeout=2.0)
    assert out.read_bytes() == png


@pytest.mark.parametrize("body", ["time.sleep(60)\n",
                                  "open(out, 'wb').write(b'\\x89PNG\\r\\n\\x1a\\n' + bytes(40))\n"
                                  "time.sleep(60)\n"], ids=["nothing", "half a PNG"])
def test_a_browser_that_writes_no_whole_picture_in_time_is_an_error(tmp_path, page, monkeypatch,
                                                                    body):
    monkeypatch.setenv("FIN_CHROMIUM", _browser(tmp_path, body))
    with pytest.raises(BrowserError, match=r"longer than 2 s on .*page\.html and wrote no picture"):
        screenshot(page, tmp_path / "shot.png", timeout=2.0)


# A live viewer's page is pictured over the DevTools protocol (a pipe on descriptors 3 and 4).
LIVE = "http://127.0.0.1:7000/static/"

_DEVTOOLS = """#!/usr/bin/env python3
import base64, json, os, sys, time
PNG = {png!r}
buf = b""
def send(msg, split=False):
    data = json.dumps(msg).encode() + b"\\0"
    if split:  # a reply that arrives in two pieces
        os.write(4, data[:7]); time.sleep(0.05); data = data[7:]
    os.write(4, data)
while True:
    chunk = os.read(3, 65536)
    if not chunk:
        sys.exit(0)
    buf += chunk
    while b"\\0" in buf:
        raw, buf = buf.split(b"\\0", 1)
        m = json.loads(raw)
        result = {{"Target.createTarget": {{"targetId": "T"}},
                  "Target.attachToTarget": {{"sessionId": "S"}},
                  "Page.navigate": {{"frameId": "F"}},
                  "Runtime.evaluate": {{"result": {{"type": "number", "value": 3}}}},
                  "Page.captureScreenshot": {{"data": base64.b64encode(PNG).decode()}}}}.get(
                      m["method"], {{}})
        if m["method"] == "Runtime.evaluate" and {hang}:
            time.sleep(60)
        send({{"id": m["id"], "result": result, "sessionId": m.get("sessionId")}},
             split=m["method"] == "Page.captureScreenshot")
        if m["method"] == "Page.navigate":
            send({{"method": "Page.loadEventFired", "params": {{}}, "sessionId": "S"}})
        if m["method"] == "Browser.close":
            sys.exit(0)
"""


def _devtools_browser(tmp_path, hang: bool) -> str:
    return _executable(tmp_path, _DEVTOOLS.format(png=_png_bytes(), hang=hang))


def test_a_live_page_is_pictured_over_the_devtools_pipe(tmp_path, monkeypatch):
    monkeypatch.setenv("FIN_CHROMIUM", _devtools_browser(tmp_path, hang=False))
    out = screenshot(LIVE, tmp_path / "live.png", timeout=10.0)
    assert out.read_bytes() == _png_bytes()
    assert not list(tmp_path.glob("*.part"))


def test_a_live_page_that_never_says_it_is_drawn_is_an_error_in_time(tmp_path, monkeypatch):
    monkeypatch.setenv("FIN_CHROMIUM", _devtools_browser(tmp_path, hang=True))
    with pytest.raises(BrowserError, match=r"longer than 2 s on http://127\.0\.0\.1:7000/static/ "
                                           r"and wrote no picture"):
        screenshot(LIVE, tmp_path / "live.png", timeout=2.0)
    assert not (tmp_path / "live.png").exists()
