"""Ctrl-C on ``fin-kinematics stream --port``: the motion stops, the servos are told to hold
(or go limp, as their spec's ``on_stop`` says), and nothing but that stop follows.

The Maestro is a pseudo-terminal: the command writes to the slave side (``--port /dev/pts/N``),
the test reads every byte from the master side, each chunk stamped with the time it was read,
and parses the packets. The motion is a ramp, so that two motion frames never carry the same
targets: a frame repeated is the hold. SIGINT comes at 50 moments (after 0 to 24 frames, at a
tenth to a whole period into the next one) while a busy loop runs on every core.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
import tty
from pathlib import Path

import numpy as np
import pytest

from fin_kinematics.servos import DEFAULT_SERVOS_PATH, load_servos, parse_servos, tomllib

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")

RATE = 50.0  # frames per second: a period of 20 ms
SET_TARGET, SET_SPEED, SET_ACCELERATION = 0x84, 0x87, 0x89
RUNS = 50
AT_ONCE = 5  # children streaming at the same time
#: A generous bound [s] on the time from the signal to the stop read on the port: the command
#: stops within a frame (20 ms); the rest is a loaded machine's scheduling.
BOUND = 1.0


def _blocked():
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})


@pytest.fixture(scope="module")
def cpu_load():
    """A busy loop per core for the test's time (bounded: each ends by itself after 3 minutes),
    killed at the end."""
    code = "import time\nend = time.monotonic() + 180\nwhile time.monotonic() < end:\n    pass\n"
    loops = [subprocess.Popen([sys.executable, "-c", code]) for _ in range(os.cpu_count() or 1)]
    yield
    for p in loops:
        p.kill()
    for p in loops:
        p.wait()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stream_stop")
    # alpha ramps at 3 deg/s: 0.06 deg, about 0.67 us, from one frame to the next
    t = np.arange(0.0, 30.0 + 1e-9, 0.02)
    ramp = tmp / "ramp.csv"
    ramp.write_text("t_s,alpha_deg,beta_deg\n" + "".join(
        f"{x:.6f},{-45.0 + 3.0 * x:.6f},0\n" for x in t))
    text = DEFAULT_SERVOS_PATH.read_text()
    head, sep, rest = text.partition("[servo.theta_5]")
    mixed = tmp / "servos_limp.toml"
    mixed.write_text(head + sep + rest.replace('on_stop = "hold"', 'on_stop = "limp"', 1))
    specs = {"hold": (None, load_servos()), "theta_5 limp": (mixed, load_servos(mixed))}
    assert specs["theta_5 limp"][1]["theta_5"].on_stop == "limp"
    assert specs["theta_5 limp"][1]["theta_1"].on_stop == "hold"
    return ramp, specs


def _packets(data: bytes) -> list[tuple[int, int, int]]:
    """(command, channel, value) of every compact-protocol packet; anything else fails."""
    assert len(data) % 4 == 0, f"{len(data)} bytes: a packet was cut short"
    out = []
    for i in range(0, len(data), 4):
        cmd, ch, lo, hi = data[i:i + 4]
        assert cmd in (SET_TARGET, SET_SPEED, SET_ACCELERATION), data[i:i + 4].hex()
        assert max(ch, lo, hi) < 0x80, data[i:i + 4].hex()
        out.append((cmd, ch, lo | hi << 7))
    return out


class _Run:
    """One child streaming to a pseudo-terminal, the bytes it wrote, and when they were read."""

    def __init__(self, index: int, ramp: Path, spec: Path | None, name: str):
        self.index, self.spec_name = index, name
        self.frames_before = index % 25  # signal after this many frames ...
        self.offset = (0.1 + 0.9 * ((index * 7) % 10) / 9) / RATE  # ... and this far into the next
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        cmd = [sys.executable, "-m", "fin_kinematics", "stream", "--signal", str(ramp),
               "--rate", f"{RATE:g}", "--port", os.ttyname(self.slave)]
        if spec is not None:
            cmd += ["--servos", str(spec)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, preexec_fn=_blocked)
        self.chunks: list[tuple[float, bytes]] = []
        self.armed_at: float | None = None  # when the wanted frames had arrived
        self.signalled: float | None = None

    def bytes_read(self) -> int:
        return sum(len(c) for _, c in self.chunks)

    def read(self) -> None:
        data = os.read(self.master, 65536)
        self.chunks.append((time.monotonic(), data))

    def drain(self) -> None:
        while select.select([self.master], [], [], 0)[0]:
            self.read()

    def close(self) -> None:
        os.close(self.master)
        os.close(self.slave)


def _run_all(ramp, specs) -> list[tuple[_Run, str, str]]:
    names = list(specs)
    pending = list(range(RUNS))
    live: list[_Run] = []
    done = []
    deadline = time.monotonic() + 600  # a hung child fails, not the suite
    while pending or live:
        assert time.monotonic() < deadline, "the runs took too long"
        while pending and len(live) < AT_ONCE:
            i = pending.pop(0)
            name = names[i % len(names)]
            live.append(_Run(i, ramp, specs[name][0], name))
        ready = select.select([r.master for r in live], [], [], 0.002)[0]
        for r in live:
            if r.master in ready:
                r.read()
            if r.signalled is not None:
                continue
            if r.armed_at is None and r.bytes_read() >= 24 + 12 * r.frames_before:
                r.armed_at = time.monotonic()
            if r.armed_at is not None and time.monotonic() >= r.armed_at + r.offset:
                r.drain()  # what was written before the signal is read before it
                r.signalled = time.monotonic()
                r.proc.send_signal(signal.SIGINT)
        for r in list(live):
            if r.proc.poll() is not None:
                time.sleep(0.01)
                r.drain()
                out, err = r.proc.communicate()
                r.close()
                live.remove(r)
                done.append((r, out, err))
    return sorted(done, key=lambda d: d[0].index)


@pytest.mark.slow
def test_ctrl_c_stops_the_stream_and_tells_the_servos_to_hold_or_go_limp(inputs, cpu_load):
    ramp, specs = inputs
    lateness, gap, after = [], [], []
    for run, out, err in _run_all(ramp, specs):
        what = f"run {run.index} ({run.spec_name}, after {run.frames_before} frames)"
        assert run.proc.returncode == 130, (what, out, err)
        assert err == "fin-kinematics stream: interrupted\n", (what, err)
        assert "Traceback" not in out, (what, out)
        packets = _packets(b"".join(c for _, c in run.chunks))
        limits, rest = packets[:6], packets[6:]
        assert [p[0] for p in limits] == [SET_SPEED, SET_ACCELERATION] * 3, (what, limits)
        servos = specs[run.spec_name][1]
        channels = [servos[j].channel for j in ("theta_1", "theta_5", "psi")]
        limp = [servos[j].channel for j in ("theta_1", "theta_5", "psi")
                if servos[j].on_stop == "limp"]
        assert all(p[0] == SET_TARGET for p in rest), (what, rest)
        # the stop: a limp servo is sent 0; a holding one its last target, once a frame was sent
        n_stop = 3 if len(rest) > len(limp) else len(limp)
        assert (len(rest) - n_stop) % 3 == 0, (what, len(rest))
        frames = [rest[i:i + 3] for i in range(0, len(rest) - n_stop, 3)]
        stop = rest[len(rest) - n_stop:]
        for f in frames:
            assert [p[1] for p in f] == channels, (what, f)
            assert all(p[2] > 0 for p in f), (what, f)
        # the ramp: every motion frame differs from the one before it (the targets rise)
        ramp_ch0 = [f[0][2] for f in frames]
        assert all(b > a for a, b in zip(ramp_ch0, ramp_ch0[1:])), (what, ramp_ch0)
        if frames:
            last = {p[1]: p[2] for p in frames[-1]}
            assert [(p[1], p[2]) for p in stop] == [
                (ch, 0 if ch in limp else last[ch]) for ch in channels], (what, stop, last)
        else:
            assert [(p[1], p[2]) for p in stop] == [(ch, 0) for ch in limp], (what, stop)
        assert run.signalled is not None, what
        # when the stop was read, and how many motion frames were read after the signal
        t_bytes, seen = [], 0
        for t, c in run.chunks:
            t_bytes += [t] * len(c)
        if stop:
            t_stop = t_bytes[-1]
            lateness.append(t_stop - run.signalled)
            assert t_stop - run.signalled < BOUND, (what, t_stop - run.signalled)
            if frames:  # from the last motion frame read to the stop read
                gap.append(t_stop - t_bytes[24 + 12 * len(frames) - 1])
        first_frame_byte = 24
        for i, _ in enumerate(frames):
            if t_bytes[first_frame_byte + 12 * i] > run.signalled:
                seen += 1
        after.append(seen)
    assert len(lateness) >= RUNS // 2  # most runs had a stop to measure
    late, gap = np.array(lateness) * 1e3, np.array(gap) * 1e3
    print(f"\nstop read {np.median(late):.1f} ms (median), {np.percentile(late, 90):.1f} ms "
          f"(p90), {late.max():.1f} ms (max) after the signal over {late.size} runs, "
          f"{np.median(gap):.1f} / {np.percentile(gap, 90):.1f} / {gap.max():.1f} ms after the "
          f"last motion frame (period {1e3 / RATE:g} ms); motion "
          f"frames read after the signal: {sorted(after)[-1]} at most ({sum(after)} in all)")


@pytest.mark.parametrize("value", ['"freeze"', '"Hold"', "0", "true"])
def test_an_unknown_on_stop_is_refused_by_name_before_anything_is_sent(tmp_path, value):
    spec = tmp_path / "servos.toml"
    spec.write_text(DEFAULT_SERVOS_PATH.read_text().replace('on_stop = "hold"',
                                                            f"on_stop = {value}", 1))
    master, slave = os.openpty()
    try:
        r = subprocess.run([sys.executable, "-m", "fin_kinematics", "stream", "--scenario", "1",
                            "--port", os.ttyname(slave), "--servos", str(spec)],
                           capture_output=True, text=True, timeout=120)
        sent = os.read(master, 4096) if select.select([master], [], [], 0.2)[0] else b""
    finally:
        os.close(master)
        os.close(slave)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and "on_stop" in lines[0] and "theta_1" in lines[0] \
        and "hold, limp" in lines[0], r.stderr
    assert sent == b""


def test_a_spec_without_on_stop_holds_and_the_stop_packet_follows_it():
    from fin_kinematics.hardware.maestro import Maestro
    text = DEFAULT_SERVOS_PATH.read_text()
    assert "on_stop" in text
    data = tomllib.loads(text)
    for entry in data["servo"].values():
        del entry["on_stop"]
    servos = parse_servos(data)
    assert {s.on_stop for s in servos.values()} == {"hold"}

    class Port:
        def __init__(self):
            self.data = b""

        def write(self, b):
            self.data += b

    last = {0: 1400.0, 1: 1600.25, 2: 1500.0}
    m = Maestro(Port())
    assert m.stop(servos, None) == b"" and m.port.data == b""  # nothing sent: nothing to hold
    m.stop(servos, last)
    assert m.port.data == m.frame_packet(last)  # the last targets again, in channel order
    data["servo"]["theta_5"]["on_stop"] = "limp"
    mixed = parse_servos(data)
    # 0 stops the channel's pulses (Maestro: target 0)
    assert Maestro(Port()).stop_packet(mixed, last) == (
        m.target_packet(0, 1400.0) + bytes([0x84, 1, 0, 0]) + m.target_packet(2, 1500.0))
    assert Maestro(Port()).stop_packet(mixed, None) == bytes([0x84, 1, 0, 0])


def test_a_frame_that_breaks_a_limit_stops_the_stream_the_same_way(inputs, tmp_path):
    ramp, _ = inputs
    spec = tmp_path / "slow.toml"  # theta_1 may turn at 1 deg/s: the ramp's 3 deg/s breaks it
    spec.write_text(DEFAULT_SERVOS_PATH.read_text().replace("speed_max_deg_s = 300.0",
                                                            "speed_max_deg_s = 1.0", 1))
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        r = subprocess.run([sys.executable, "-m", "fin_kinematics", "stream", "--signal",
                            str(ramp), "--rate", f"{RATE:g}", "--port", os.ttyname(slave),
                            "--servos", str(spec)], capture_output=True, text=True, timeout=120)
        data = b""
        while select.select([master], [], [], 0.2)[0]:
            data += os.read(master, 65536)
    finally:
        os.close(master)
        os.close(slave)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.splitlines()) == 1 and "frame 1" in r.stderr and "speed" in r.stderr
    packets = _packets(data)[6:]
    # frame 0, then the stop: frame 0's targets again; frame 1 was never sent
    assert len(packets) == 6 and packets[3:] == packets[:3], packets
    assert "stopped: " in r.stdout
