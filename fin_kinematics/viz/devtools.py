"""Headless Chromium driven over its DevTools protocol through a pipe.

With ``--remote-debugging-pipe`` Chromium reads commands on file descriptor 3 and writes replies
and events on descriptor 4, each a JSON message ended by a NUL byte (the protocol of
https://chromedevtools.github.io/devtools-protocol/). A live page is pictured this way: navigate,
wait until the page says it is drawn (a JavaScript promise), capture. ``--virtual-time-budget``
is not used for live pages: its clock waits for pending network activity, and a live viewer keeps
a websocket open, so the budget may never expire.
"""

from __future__ import annotations

import base64
import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

#: Started by Python in place of Chromium: puts the pipe's ends on descriptors 3 and 4 (the
#: ones ``--remote-debugging-pipe`` uses), closes the originals, then becomes Chromium.
_LAUNCH = ("import os, sys\n"
           "r, w = int(sys.argv[1]), int(sys.argv[2])\n"
           "os.dup2(r, 3); os.dup2(w, 4); os.close(r); os.close(w)\n"
           "os.execv(sys.argv[3], sys.argv[3:])\n")


class DevToolsError(RuntimeError):
    """Chromium's reply was an error, it closed the pipe, or the time ran out."""


class DevToolsTimeout(DevToolsError):
    """The deadline passed before Chromium answered."""


class DevTools:
    """One headless Chromium and its pipe; every call waits at most until ``deadline``
    (a ``time.monotonic()`` value) and raises :class:`DevToolsError` past it."""

    def __init__(self, exe: str, flags: list[str], deadline: float):
        import fcntl  # POSIX: the pipe's descriptors are inherited by number
        self.deadline = deadline
        to_r, to_w = os.pipe()
        from_r, from_w = os.pipe()
        # descriptors >= 10, so that putting them on 3 and 4 in the child cannot clobber each other
        child_r = fcntl.fcntl(to_r, fcntl.F_DUPFD_CLOEXEC, 10)
        child_w = fcntl.fcntl(from_w, fcntl.F_DUPFD_CLOEXEC, 10)
        for fd in (to_r, from_w):
            os.close(fd)
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", _LAUNCH, str(child_r), str(child_w), exe, *flags,
                 "--remote-debugging-pipe", "about:blank"],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                pass_fds=(child_r, child_w), start_new_session=True)
        finally:
            os.close(child_r)
            os.close(child_w)
        self._out, self._in = to_w, from_r
        self._buffer = b""
        self._events: list[dict] = []
        self._next = 0

    def _left(self) -> float:
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise DevToolsTimeout("time ran out")
        return left

    def _receive(self) -> dict:
        while b"\0" not in self._buffer:
            ready, _, _ = select.select([self._in], [], [], self._left())
            if not ready:
                raise DevToolsTimeout("time ran out")
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise DevToolsError(f"Chromium closed its pipe (status {self.proc.poll()})")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send one command and return its result; events met on the way are kept."""
        self._next += 1
        message = {"id": self._next, "method": method, "params": params or {}}
        if session is not None:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        while data:
            _, ready, _ = select.select([], [self._out], [], self._left())
            if not ready:
                raise DevToolsTimeout("time ran out")
            data = data[os.write(self._out, data):]
        while True:
            reply = self._receive()
            if reply.get("id") == self._next:
                if "error" in reply:
                    raise DevToolsError(f"{method}: {reply['error'].get('message', reply['error'])}")
                return reply.get("result", {})
            if "method" in reply:
                self._events.append(reply)

    def event(self, method: str, session: str | None = None) -> dict:
        """Wait for the next event ``method`` (of ``session``) and return its parameters."""
        while True:
            for i, e in enumerate(self._events):
                if e["method"] == method and e.get("sessionId") == session:
                    del self._events[i]
                    return e.get("params", {})
            reply = self._receive()
            if "method" in reply:
                self._events.append(reply)

    def close(self, ask: bool = True) -> None:
        """Ask Chromium to close (``ask``), else end it; it is ended if it has not closed
        within 5 s."""
        try:
            if ask and self.proc.poll() is None:
                self.deadline = max(self.deadline, time.monotonic() + 2.0)
                self.call("Browser.close")
        except (DevToolsError, OSError):
            pass
        finally:
            for fd in (self._out, self._in):
                os.close(fd)
            if not ask:
                self._end()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._end()
                self.proc.wait()

    def _end(self) -> None:
        # Chromium and its helpers are one process group of their own (a Ctrl-C reaches this
        # process, which ends them all)
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def __enter__(self) -> "DevTools":
        return self

    def __exit__(self, kind, *exc) -> None:
        self.close(ask=kind is None)


def capture(exe: str, flags: list[str], url: str, out: Path, size: tuple[int, int], ready: str,
            timeout: float) -> Path:
    """Open ``url`` at ``size`` (width, height) [px], wait for the JavaScript promise ``ready``
    to resolve, and write the page's picture to ``out`` (PNG; whole or not at all)."""
    w, h = size
    with DevTools(exe, flags, time.monotonic() + timeout) as chrome:
        target = chrome.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = chrome.call("Target.attachToTarget",
                              {"targetId": target, "flatten": True})["sessionId"]
        chrome.call("Emulation.setDeviceMetricsOverride",
                    {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False}, session)
        chrome.call("Page.enable", session=session)
        nav = chrome.call("Page.navigate", {"url": url}, session)
        if nav.get("errorText"):
            raise DevToolsError(f"{url}: {nav['errorText']}")
        chrome.event("Page.loadEventFired", session)
        drawn = chrome.call("Runtime.evaluate", {"expression": ready, "awaitPromise": True,
                                                 "returnByValue": True}, session)
        if "exceptionDetails" in drawn:
            raise DevToolsError(f"the page's readiness check failed: "
                                f"{drawn['exceptionDetails'].get('text', '')}")
        png = base64.b64decode(chrome.call("Page.captureScreenshot", {"format": "png"},
                                           session)["data"])
    part = out.with_name(out.name + ".part")
    part.write_bytes(png)
    os.replace(part, out)
    return out
