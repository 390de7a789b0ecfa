"""Inputs the fin cannot honour, met through the real command line: one line on stderr naming
the input, exit status 2, no traceback, nothing written."""

import subprocess
import sys

import pytest

from fin_kinematics.servos import DEFAULT_SERVOS_PATH


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", *map(str, args)],
                          capture_output=True, text=True, timeout=120, env=env)


def refused(r, *needles):
    """The one stderr line of a refused run (exit 2, no traceback), holding each needle."""
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def _spec_file(tmp_path, old: str, new: str):
    text = DEFAULT_SERVOS_PATH.read_text()
    assert old in text
    path = tmp_path / "servos.toml"
    path.write_text(text.replace(old, new, 1))
    return path


# -- servo pulses ----------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new, needle", [
    ("pulse_max_us = 2500.0", "pulse_max_us = 6000.0",
     "pulse_max_us = 6000 must lie in [0.25, 4095.75] us, the pulses the Maestro can send"),
    ("pulse_min_us = 500.0", "pulse_min_us = 0.1", "pulse_min_us = 0.1 must lie in"),
])
def test_a_spec_beyond_the_controller_is_refused_by_every_command(tmp_path, old, new, needle):
    spec = _spec_file(tmp_path, old, new)
    out = tmp_path / "out"
    out.mkdir()
    for cmd in (("commands", "--scenario", "2", "--rate", "50", "--out", out / "c.csv"),
                ("power", "--scenario", "2", "--samples-per-cycle", "16", "--csv", out / "p.csv"),
                ("stream", "--dry-run", "--scenario", "2"),
                ("stream", "--port", "loop://", "--scenario", "2")):
        r = run(*cmd, "--servos", spec)
        refused(r, f"fin-kinematics {cmd[0]}: error: servo spec", "servo 'theta_1'", needle)
        assert r.stdout == "", cmd  # not one frame printed or sent
    assert list(out.iterdir()) == []


# -- fin descriptions that cannot work -----------------------------------------------------------
def _urdf(tmp_path, old, new, name="bad.urdf"):
    from fin_kinematics.paths import URDF_PATH
    text = URDF_PATH.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, needle", [
    ('<axis xyz="1 0 0"/>', '<axis xyz="0 0 0"/>',
     "joint 'theta_1': <axis xyz='0 0 0'> must be a unit vector (a zero axis"),
    ('<mesh filename="', '<mesh file="',  # only urdfdom notices: its complaint on one line
     "Pinocchio cannot build a model from it (urdfdom: Mesh must contain a filename attribute)"),
])
def test_a_fin_that_cannot_work_is_refused_in_one_line(tmp_path, old, new, needle):
    urdf = _urdf(tmp_path, old, new)
    r = run("solve", "--theta1", "10", "--theta5", "5", "--urdf", urdf)
    refused(r, f"fin-kinematics solve: error: URDF {str(urdf)!r}", needle)
    assert "at line" not in r.stderr and r.stdout == ""


def test_a_xacro_error_is_one_line_without_temporary_paths(tmp_path):
    out = tmp_path / "v" / "fin.urdf"
    r = run("urdf", "prefix:=${1/0}", "-o", out)
    line = refused(r, "xacro could not render fin.urdf.xacro: division by zero when evaluating "
                      "expression '1/0'")
    assert "/tmp" not in line and "inertials" not in line and "'L1'" not in line
    assert not out.exists()


# -- absurd magnitudes ------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new, needle", [
    ("stall_current_A = 2.5", "stall_current_A = 1e-300",
     "field stall_current_A = 1e-300 must lie in [0.001, 1000] A"),
    ("[servo.theta_1]", "[wire]\npulley_radius_mm = 1e300\n\n[servo.theta_1]",
     "[wire]: field pulley_radius_mm = 1e+300 must lie in [0.01, 1000] mm"),
])
def test_absurd_servo_spec_magnitudes_are_refused_by_name(tmp_path, old, new, needle):
    csv = tmp_path / "p.csv"
    r = run("power", "--scenario", "2", "--samples-per-cycle", "16", "--csv", csv,
            "--servos", _spec_file(tmp_path, old, new))
    refused(r, needle)
    assert r.stdout == "" and not csv.exists()


def _signal(tmp_path, rows, name="s.csv"):
    path = tmp_path / name
    path.write_text("t_s,alpha_deg,beta_deg\n" + "".join(f"{a},{b},{c}\n" for a, b, c in rows))
    return path


def test_a_signal_with_a_subnormal_time_step_is_refused_without_numpy_warnings(tmp_path):
    sig = _signal(tmp_path, [(0, 0, 0), (5e-324, 1, 1), (1, 2, 2)])
    for cmd in (("power", "--signal", sig), ("commands", "--signal", sig),
                ("study", "--signal", sig, "--k", "1")):
        r = run(*cmd)
        refused(r, "t[1] - t[0] = 4.94e-324 s: samples must lie at least 1e-06 s apart")
        assert "Warning" not in r.stderr and r.stdout == ""


def test_an_oversized_csv_field_is_one_line(tmp_path):
    sig = tmp_path / "big.csv"
    sig.write_text("t_s,alpha_deg,beta_deg\n0,0,0\n1," + "1" * 200_000 + ",0\n")
    r = run("study", "--signal", sig, "--k", "1")
    refused(r, "big.csv line 3: not a CSV row (field larger than field limit")


# -- options that do not apply ----------------------------------------------------------------------
@pytest.mark.slow
def test_options_that_do_not_apply_are_refused(tmp_path):
    sig = _signal(tmp_path, [(round(0.1 * i, 1), 10 * (i % 3), 2) for i in range(20)])
    out = tmp_path / "out"
    out.mkdir()
    cases = [
        (("study", "--signal", sig, "--f", "1", "--out", out / "st"),
         "--f = 1 does not apply to --signal: it goes with --input cpg"),
        (("study", "--signal", sig, "--duration", "2", "--out", out / "st"),
         "--duration = 2 does not apply to --signal"),
        (("study", "--input", "natural", "--alpha-max", "30", "--out", out / "st"),
         "--alpha-max = 30 does not apply to --input natural: it goes with --input cpg"),
        (("power", "--signal", sig, "--period", "100", "--csv", out / "p.csv"),
         "--period = 100 s does not apply to this --signal: its 20 samples span 2 s"),
        (("commands", "--phase", "2", "--out", out / "c.csv"),
         "--phase = 2 does not apply to the CPG input: it goes with --input natural"),
        (("commands", "--signal", sig, "--rate", "50", "--out", out / "c.csv"),
         "--rate = 50 does not apply to --signal"),
        (("stream", "--dry-run", "--input", "natural", "--f", "1"),
         "--f = 1 does not apply to --input natural"),
        (("workspace", "--port", "70000", "--quick", "--out", out / "ws"),
         "--port 70000 goes with --view"),
        (("workspace", "--view", "--port", "70000", "--quick", "--out", out / "ws"),
         "--port 70000 must be an integer in [0, 65535]"),
        (("snapshot", "--alpha", "10", "--beta", "5", "--time", "2", "--out", out / "x.png"),
         "--time = 2 does not apply to one state (--alpha)"),
    ]
    for cmd, needle in cases:
        r = run(*cmd)
        refused(r, f"fin-kinematics {cmd[0]}: error: ", needle)
        assert r.stdout == "", cmd
    assert list(out.iterdir()) == []  # nothing written
    r = run("power", "--signal", sig, "--period", "1")  # two whole cycles: accepted
    assert r.returncode == 0 and "2 cycle(s) of 1 s" in r.stdout, r.stderr
