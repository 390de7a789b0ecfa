"""The "Simulate it" page (docs/simulate.md) runs as written: its Python blocks are executed
verbatim (by tests/test_readme_commands.py, which runs every page's blocks; here: that they are
there), its command is started, and its picture's command is the one the tests check."""

import re
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from viz_support import default_port_turn


ROOT = Path(__file__).resolve().parents[1]
SECTION = (ROOT / "docs" / "simulate.md").read_text()


def _blocks(language):
    return re.findall(rf"```{language}\n(.*?)```", SECTION, re.S)


def test_the_section_has_the_mujoco_drake_and_robot_snippets():
    python = _blocks("python")
    assert len(python) == 3
    assert "mujoco.MjModel.from_xml_path" in python[0] and "DiscreteContactApproximation.kSap" \
        in python[1] and "fk.load_robot()" in python[2]


@pytest.mark.parametrize("index", [0, 1, 2], ids=["mujoco", "drake", "robot"])
def test_python_snippet_runs_verbatim(index):
    """Each block is one that the docs' snippet test runs verbatim, with the extra it needs
    named beside it (the sim extra for MuJoCo and Drake)."""
    from test_readme_commands import PYTHON
    block = _blocks("python")[index]
    (snippet,) = [s for s in PYTHON if s.path.name == "simulate.md" and s.code == block]
    assert snippet.extras == ({"sim"} if index < 2 else set())


@pytest.mark.slow
def test_the_robot_view_command_starts_and_stops():
    (command,) = [line.split("#")[0].strip() for block in _blocks("bash")
                  for line in block.splitlines() if line.strip()]
    argv = shlex.split(command)
    assert argv[:2] == ["fin-kinematics", "view"]
    with default_port_turn(argv):  # one viewer on the default port at a time
        _starts_and_stops(argv)


def _starts_and_stops(argv):
    for attempt in range(3):  # the command's default port may be held by another viewer
        p = subprocess.Popen([sys.executable, "-m", "fin_kinematics", *argv[1:]],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            first = p.stdout.readline()
            if not first and p.wait(timeout=30) == 2:
                err = p.stderr.read()
                assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
                if "already in use" in err:
                    if attempt < 2:
                        time.sleep(5)
                        continue
                    pytest.skip(f"the README command's port is held by another process: {err}")
            assert first.startswith("fin-kinematics view: http://127.0.0.1:"), p.stderr.read()
            assert "showing manta" in p.stdout.readline()
            assert p.stdout.readline().strip() == "Ctrl-C to stop"  # it plays now
            p.send_signal(signal.SIGINT)
            out, err = p.communicate(timeout=60)
        finally:
            if p.poll() is None:
                p.kill()
                p.communicate()
        assert p.returncode == 130 and err.strip() == "fin-kinematics view: interrupted", err
        return


def test_the_picture_and_its_command():
    from test_robot_viz import ROBOT_COMMAND
    assert "![The manta robot" in SECTION and "(img/manta.png)" in SECTION
    assert f"fin-kinematics {' '.join(ROBOT_COMMAND)} docs/img/manta.png" in SECTION


def test_drake_is_in_the_test_and_sim_extras_from_python_3_11():
    """Drake's wheels for Python 3.10 stop at 1.39: the extras ask for it on 3.11 and later only,
    MuJoCo everywhere, and the section says so."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    from packaging.requirements import Requirement
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    for extra in ("test", "sim"):
        reqs = {r.name: r for r in map(Requirement, extras[extra])}
        drake, mujoco = reqs["drake"], reqs["mujoco"]
        assert mujoco.marker is None
        assert drake.marker.evaluate({"python_version": "3.11"})
        assert not drake.marker.evaluate({"python_version": "3.10"})
        assert not any(drake.specifier.contains(v) for v in ("1.39.0", "1.40.0"))
    assert "3.10 stop at 1.39" in " ".join(SECTION.split())
