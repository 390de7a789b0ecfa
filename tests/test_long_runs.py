"""Long runs in bounded memory: the inverse dynamics of a long run computed a block at a time
gives what one pass gives; ``power`` and ``commands`` cost well under 1 kB of peak memory per
sample (the peak RSS of two runs of different lengths, measured by the kernel); and the inputs
that would need more are refused by name with one line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fin_kinematics as fk
from fin_kinematics.dynamics import FinDynamics, inverse_dynamics, trajectory_dynamics
from fin_kinematics.dynamics.cycles import cpg_cycles
from fin_kinematics.dynamics.power import power_report
from fin_kinematics.hardware import servo_commands


@pytest.fixture(scope="module")
def fin():
    return fk.load()


@pytest.mark.parametrize("k, medium", [(0.4, "water"), (1.0, "air")])
def test_a_long_run_in_blocks_gives_what_one_pass_gives(fin, k, medium):
    traj = fk.solve_trajectory(fin, cpg_cycles(samples_per_cycle=900), k)
    dyn = FinDynamics(fin, medium=medium)
    whole = trajectory_dynamics(dyn, traj, block=10_000)
    blocks = trajectory_dynamics(dyn, traj, block=97)  # 9 whole blocks and a part
    assert whole.kinematics is not None and blocks.kinematics is None
    for key in ("tau", "ball_force", "water_power", "water_force"):
        a, b = whole.arrays[key], blocks.arrays[key]
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(a))), key
    # the per-sample results of a run in blocks are computed again when asked for
    assert np.array_equal([s.joint_torques for s in whole.samples[:5]],
                          [s.joint_torques for s in blocks.samples[:5]])


def test_power_and_commands_are_unchanged_by_the_blocks(fin, monkeypatch):
    traj = fk.solve_trajectory(fin, cpg_cycles(samples_per_cycle=600), 0.4)
    dyn = FinDynamics(fin)
    one = power_report(dyn, traj)
    c_one = servo_commands(traj, dynamics=dyn, check_limits=False)
    monkeypatch.setattr(inverse_dynamics, "BLOCK", 64)
    other = power_report(dyn, traj)
    c_other = servo_commands(traj, dynamics=dyn, check_limits=False)
    assert other.dynamics.kinematics is None  # it did go in blocks
    a, b = one.to_dict(), other.to_dict()
    for key, v in a.items():
        if isinstance(v, float):
            assert b[key] == pytest.approx(v, rel=1e-12, abs=1e-15), key
    for name, col in one.columns().items():
        assert np.allclose(other.columns()[name], col, rtol=1e-12, atol=1e-15), name
    for name, col in c_one.columns().items():
        assert np.allclose(c_other.columns()[name], col, rtol=1e-12, atol=1e-15), name


def _signal(path: Path, rows: int) -> Path:
    t = np.arange(rows) / 100.0
    w = 2.0 * np.pi * 0.15 * t
    np.savetxt(path, np.column_stack([t, 60.0 * np.sin(w), 25.0 * np.cos(w)]), delimiter=",",
               header="t_s,alpha_deg,beta_deg", comments="", fmt="%.9g")
    return path


def _peak_rss(args: list[str], cwd: Path) -> int:
    """The command's peak resident memory [bytes], as the kernel counted it (wait4)."""
    p = subprocess.Popen([sys.executable, "-m", "fin_kinematics", *args], cwd=cwd,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    err = p.stderr.read().decode()
    p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    assert p.returncode == 0, err
    return usage.ru_maxrss * 1024


@pytest.mark.slow
@pytest.mark.parametrize("command, out", [("power", "--csv"), ("commands", "--out")])
def test_a_long_signal_costs_under_1_kB_per_sample(tmp_path, command, out):
    # 10^4 and 6 x 10^4 samples: 11 kB per sample, what it cost before, would be 550 MB more
    short, long = _signal(tmp_path / "short.csv", 10_000), _signal(tmp_path / "long.csv", 60_000)
    rss = [_peak_rss([command, "--signal", str(s), out, str(tmp_path / f"{s.stem}_out.csv")],
                     tmp_path) for s in (short, long)]
    per_sample = (rss[1] - rss[0]) / 50_000
    print(f"{command}: {per_sample:.0f} bytes per sample ({rss})")
    assert per_sample < 1000, f"{per_sample:.0f} bytes per sample ({rss})"
    rows = sum(1 for _ in open(tmp_path / "long_out.csv"))
    assert rows == 60_001


@pytest.mark.parametrize("args, needle", [
    (("power", "--cycles", "100000"), "--cycles = 100000 must be an integer in [1, 10000]"),
    (("power", "--cycles", "0"), "--cycles = 0 must be an integer in [1, 10000]"),
    (("power", "--cycles", "2000", "--samples-per-cycle", "10000"),
     "--cycles 2000 x --samples-per-cycle 10000 = 20,000,000 samples, more than the "
     "10,000,000 a run may have"),
    (("power", "--samples-per-cycle", "100001"), "--samples-per-cycle = 100001 must be an"),
    (("animate", "--scenario", "1", "--fps", "1e9", "--out", "x.html"),
     "--fps = 1e+09 frames/s must lie in [1, 120] frames/s"),
    (("animate", "--scenario", "1", "--fps", "1e-9", "--out", "x.gif"),
     "--fps = 1e-09 frames/s must lie in [1, 120] frames/s"),
])
def test_runs_beyond_the_caps_are_refused_with_one_line(tmp_path, args, needle):
    r = subprocess.run([sys.executable, "-m", "fin_kinematics", *args], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command, words", [
    ("power", ["1-10000", "10,000,000", "16-100000"]),
    ("animate", ["1-120"]),
])
def test_the_caps_are_stated_in_the_help(command, words):
    r = subprocess.run([sys.executable, "-m", "fin_kinematics", command, "--help"],
                       capture_output=True, text=True, timeout=120, env=dict(os.environ,
                                                                              COLUMNS="200"))
    assert r.returncode == 0
    for w in words:
        assert w in r.stdout, (w, r.stdout)


@pytest.mark.parametrize("command", ["power", "commands"])
def test_a_signal_file_over_the_sample_cap_is_refused_with_one_line(tmp_path, command):
    # the cap lowered to 1000 samples in the child, as 10^7 rows would take minutes to write
    sig = _signal(tmp_path / "sig.csv", 1001)
    code = ("import sys\nimport fin_kinematics.inputs as inputs\ninputs.MAX_SAMPLES = 1000\n"
            "from fin_kinematics.cli import main\nsys.exit(main(sys.argv[1:]))\n")
    r = subprocess.run([sys.executable, "-c", code, command, "--signal", str(sig)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "has more than 1,000 samples, the most a run may have (line " \
        "1002)" in lines[0], r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sig.csv"]
    help_text = subprocess.run([sys.executable, "-m", "fin_kinematics", command, "--help"],
                               capture_output=True, text=True, timeout=120,
                               env=dict(os.environ, COLUMNS="200")).stdout
    assert "at most 10,000,000 rows" in help_text
