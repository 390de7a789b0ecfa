"""Every code block of the README and of the docs' pages runs as written.

Shell: the commands are read from README.md and every page under docs/: each line of a ```bash (or
sh, shell, console) block, and each line of an indented code block, with ``\\`` continuations
joined; a command written on several pages (the same words, comments aside) runs once. Each runs verbatim in bash, in its
own temporary directory, with ``fin-kinematics`` and ``python`` mapped onto this interpreter and this
checkout (``python -m fin_kinematics``), so whatever a command writes lands in that directory. The
directory holds a copy of the repository's data folders (docs, urdf, meshes, notebooks, benchmarks),
so a command that reads a committed file (``--signal docs/report/scenario_3.csv``) finds it.

Exempt, by rule and not by line:
- ``pip install`` commands (the fresh-machine install and test commands, the extras): they need the
  network and a new environment; CI runs the test command itself (``.ci/run``);
- commands that serve a viewer until Ctrl-C (``fin-kinematics view``, ``--view``): these are started,
  and once they print their URL and "Ctrl-C", checked to serve their page on 127.0.0.1 and stopped
  with SIGINT, which must end them cleanly (one line, exit 130);
- ROS 2 commands (``fin-kinematics ros``, ``ros2``, ``colcon``, ``source``): they need a ROS graph
  and tools the pip wheels do not bring; tests/test_ros.py runs the node end to end in a
  loopback-only network namespace instead;
- commands that name another machine (``--scheduler``): a test sends nothing off this machine;
  tests/test_search.py runs the search on a local Dask cluster instead;
- the swimming claims (``swim --claims``): their runs take minutes (rises of 1 m from rest);
  tests/test_swim_claims.py runs them on a coarse configuration and checks what they write.

A command that needs Chromium is skipped when Chromium is missing, unless FIN_REQUIRE_BROWSER=1 (CI).
A line "`COMMAND` prints:" followed by a plain block must match what COMMAND prints.

Python: every ```python block runs verbatim, in this process, in its own temporary directory. A
block that imports a module of an optional extra (``mujoco`` and ``pydrake`` are the ``sim``
extra's) must name that extra in the paragraph just above it ("needs the `sim` extra"); where the
extra's module is not installed (Drake on Python 3.10) the block is skipped. A block that draws
with Chromium (``save_png``) follows the browser rule above.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path
from typing import NamedTuple

import pytest

from fin_kinematics.viz.browser import find_chromium

from docs_pages import PAGES, README, ROOT, rel
from viz_support import default_port_turn

SHELL_LANGUAGES = {"bash", "sh", "shell", "console"}
DATA_DIRS = ("docs", "urdf", "meshes", "notebooks", "benchmarks")
TIMEOUT = 300  # [s] per command


class Command(NamedTuple):
    line: int  # 1-based line of the page where the command starts
    text: str  # the command, continuations joined
    page: str = "README.md"  # the page, relative to the repository

    @property
    def where(self) -> str:
        return f"{self.page} line {self.line}"

    @property
    def words(self) -> list[str]:
        try:
            return shlex.split(self.text, comments=True)
        except ValueError:
            return self.text.split()

    @property
    def installs(self) -> bool:
        return "pip install" in self.text

    @property
    def ros(self) -> bool:
        w = self.words
        return w[:2] == ["fin-kinematics", "ros"] or (bool(w) and w[0] in ("ros2", "colcon", "source"))

    @property
    def serves(self) -> bool:
        w = self.words
        return w[:2] == ["fin-kinematics", "view"] or "--view" in w


def shell_commands(markdown: str) -> list[Command]:
    """The shell commands of a markdown text: lines of shell code fences and of indented blocks."""
    lines = markdown.splitlines()
    out: list[tuple[int, str]] = []
    fence: str | None = None  # the language of the open fence, "" for none
    previous_blank = True
    in_indented = False
    for i, raw in enumerate(lines, start=1):
        stripped = raw.strip()
        if stripped.startswith("```"):
            fence = stripped[3:].strip().lower() if fence is None else None
            in_indented = False
            previous_blank = False
            continue
        if fence is not None:
            if fence in SHELL_LANGUAGES and stripped and not stripped.startswith("#"):
                out.append((i, stripped[2:] if fence == "console" and stripped.startswith("$ ")
                            else stripped))
            continue
        indented = raw.startswith("    ") or raw.startswith("\t")
        if indented and stripped and (previous_blank or in_indented):
            in_indented = True
            if not stripped.startswith("#"):
                out.append((i, stripped))
        elif stripped:
            in_indented = False
        previous_blank = not stripped
    joined: list[Command] = []
    pending: tuple[int, str] | None = None
    for line, text in out:
        if pending is not None:
            line, text = pending[0], pending[1] + " " + text
            pending = None
        if text.endswith("\\"):
            pending = (line, text[:-1].rstrip())
        else:
            joined.append(Command(line, text))
    if pending is not None:
        joined.append(Command(*pending))
    return joined


COMMANDS = [c._replace(page=rel(path)) for path in PAGES
            for c in shell_commands(path.read_text(encoding="utf-8"))]
_unique: dict[str, Command] = {}
for _c in COMMANDS:
    _unique.setdefault(" ".join(_c.words), _c)  # the same words on two pages: run once
RUN = [c for c in _unique.values()
       if not c.installs and not c.serves and not c.ros and "--scheduler" not in c.words
       and not ("swim" in c.words and "--claims" in c.words)]
SERVE = [c for c in _unique.values() if not c.installs and c.serves]


def _id(c: Command) -> str:
    return f"{Path(c.page).stem}:L{c.line}:{c.text.split('#')[0].strip()[:60]}"


@pytest.fixture
def workdir(tmp_path: Path) -> tuple[Path, dict[str, str]]:
    """A directory with copies of the repository's data folders, and an environment in which
    ``fin-kinematics``, ``python`` and ``python3`` run this interpreter on this checkout."""
    for d in DATA_DIRS:
        if (ROOT / d).is_dir():
            shutil.copytree(ROOT / d, tmp_path / d)
    bin_dir = tmp_path / ".readme-bin"
    bin_dir.mkdir()
    scripts = {"fin-kinematics": f'exec "{sys.executable}" -m fin_kinematics "$@"\n',
               "python": f'exec "{sys.executable}" "$@"\n',
               "python3": f'exec "{sys.executable}" "$@"\n'}
    for name, body in scripts.items():
        p = bin_dir / name
        p.write_text("#!/bin/sh\n" + body)
        p.chmod(0o755)
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["MPLBACKEND"] = "Agg"
    return tmp_path, env


def _needs_browser_but_none(stderr: str) -> bool:
    return find_chromium() is None and "hromium" in stderr


def _skip_or_fail_without_browser(c: Command, stderr: str) -> None:
    if _needs_browser_but_none(stderr):
        if os.environ.get("FIN_REQUIRE_BROWSER") == "1":
            pytest.fail(f"{c.where} needs Chromium, and FIN_REQUIRE_BROWSER=1")
        pytest.skip(f"{c.where} needs Chromium, which is missing")


def test_the_pages_have_shell_commands():
    # a parser that found nothing would make every other test here vacuous
    texts = [c.text for c in COMMANDS]
    assert len(RUN) >= 10 and SERVE, texts
    assert any(t.startswith("fin-kinematics reproduce") for t in texts), texts
    readme = [c for c in COMMANDS if c.page == "README.md"]
    assert sum(c.installs for c in readme) >= 2, texts  # the fresh-machine commands
    assert {c.page for c in COMMANDS} > {"README.md"}, "no docs page was read"


def test_the_parser_reads_fences_indented_blocks_and_continuations():
    md = ("text\n\n    fin-kinematics reproduce   # indented\n\n```bash\n# a comment\n"
          "fin-kinematics ik \\\n  --alpha 1\n\nfin-kinematics view --port 0\n```\n"
          "```python\nimport fin_kinematics\n```\n```\nplain output\n```\n"
          "- a list item\n    continued, not code\n")
    got = shell_commands(md)
    assert [c.text for c in got] == ["fin-kinematics reproduce   # indented",
                                     "fin-kinematics ik --alpha 1", "fin-kinematics view --port 0"]
    assert [c.line for c in got] == [3, 7, 10]
    assert [c.serves for c in got] == [False, False, True]


@pytest.mark.slow
@pytest.mark.parametrize("command", RUN, ids=_id)
def test_readme_command_runs_verbatim(command: Command, workdir):
    cwd, env = workdir
    r = subprocess.run(["bash", "-c", "set -eo pipefail\n" + command.text], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=TIMEOUT)
    if r.returncode != 0:
        _skip_or_fail_without_browser(command, r.stderr)
    assert r.returncode == 0, (f"{command.where}: `{command.text}` exited "
                               f"{r.returncode}:\n{r.stderr[-3000:]}")
    assert "Traceback" not in r.stderr, r.stderr[-3000:]


def _read_lines(stream, sink: list[str]) -> None:
    for line in stream:
        sink.append(line)


@pytest.mark.slow
@pytest.mark.parametrize("command", SERVE, ids=_id)
def test_readme_server_command_serves_and_stops_on_ctrl_c(command: Command, workdir):
    with default_port_turn(command.words):  # one viewer on the default port at a time
        _serves_and_stops(command, workdir)


def _serves_and_stops(command: Command, workdir) -> None:
    cwd, env = workdir
    for attempt in range(3):
        p = subprocess.Popen(["bash", "-c", "exec " + command.text], cwd=cwd, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
        out: list[str] = []
        err: list[str] = []
        readers = [threading.Thread(target=_read_lines, args=(s, sink), daemon=True)
                   for s, sink in ((p.stdout, out), (p.stderr, err))]
        for t in readers:
            t.start()
        url = None
        try:
            deadline = time.monotonic() + 120
            # ready: it printed its URL and told the user to press Ctrl-C
            while url is None and p.poll() is None and time.monotonic() < deadline:
                text = "".join(out)
                m = re.search(r"http://127\.0\.0\.1:\d+/\S*", text)
                url = m.group(0) if m and "Ctrl-C" in text[m.end():] else None
                time.sleep(0.1)
            if url is None:
                p.wait(timeout=10)
                for t in readers:
                    t.join(timeout=5)
                stderr = "".join(err)
                if p.returncode == 2 and "already in use" in stderr and attempt < 2:
                    time.sleep(5)  # another process holds the default port: wait and retry
                    continue
                if p.returncode == 2 and "already in use" in stderr:
                    pytest.skip(f"{command.where}: its port is held by another "
                                f"process: {stderr.strip()}")
                _skip_or_fail_without_browser(command, stderr)
                pytest.fail(f"{command.where}: `{command.text}` served no URL "
                            f"(exit {p.returncode}):\n{''.join(out)}\n{stderr[-3000:]}")
            with urllib.request.urlopen(url, timeout=10) as r:
                assert r.status == 200
                assert b"<html" in r.read(4096).lower()
            p.send_signal(signal.SIGINT)  # bash and the wrapper exec'd: p is the viewer itself
            p.wait(timeout=30)
        finally:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        for t in readers:
            t.join(timeout=5)
        assert p.returncode == 130, (command.text, "".join(err)[-3000:])
        assert "".join(err).strip().endswith(": interrupted"), "".join(err)[-3000:]
        assert "Traceback" not in "".join(err)
        return


_PRINTS = re.compile(r"`(fin-kinematics [^`]+)` prints:\s*\n\s*\n```[ \t]*\n(.*?)\n```", re.S)


_PRINTED = [pytest.param(c, e, id=f"{rel(p)}:{c}") for p in PAGES
            for c, e in _PRINTS.findall(p.read_text(encoding="utf-8"))]


def test_the_pages_show_printed_output():
    assert any(p.values[0].startswith("fin-kinematics ik ") for p in _PRINTED), _PRINTED


@pytest.mark.parametrize("command, expected", _PRINTED or
                         [pytest.param(None, None, marks=pytest.mark.skip("no printed output"))])
def test_readme_printed_output_is_what_the_command_prints(command, expected, workdir):
    cwd, env = workdir
    r = subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.rstrip("\n") == expected.rstrip("\n"), (
        f"the docs' copy of `{command}`'s output is stale; it now prints:\n{r.stdout}")


# -- Python blocks ---------------------------------------------------------------------------
#: the top-level modules each optional extra brings (pyproject.toml); the runtime's are not here
EXTRA_MODULES = {"sim": {"mujoco", "pydrake"}, "notebooks": {"IPython", "jupyterlab"},
                 "benchmarks": {"scipy"}, "docs": {"mkdocs"}}
_EXTRA = re.compile(r"`(\w+)` extra")


class Snippet(NamedTuple):
    path: Path
    line: int  # 1-based line of the opening fence
    code: str
    extras: frozenset  # the extras named in the paragraph just above the block

    @property
    def where(self) -> str:
        return f"{rel(self.path)} line {self.line}"

    def imports(self) -> set[str]:
        import ast
        names = set()
        for node in ast.walk(ast.parse(self.code)):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names.add(node.module.split(".")[0])
        return names


def python_blocks(path: Path, markdown: str) -> list[Snippet]:
    """The ```python blocks of a page, each with the extras its preceding paragraph names."""
    out = []
    lines = markdown.splitlines()
    fence, start, body, prose = None, 0, [], []
    for i, raw in enumerate(lines, start=1):
        stripped = raw.strip()
        if stripped.startswith("```"):
            if fence is None:
                fence, start, body = stripped[3:].strip().lower(), i, []
            else:
                if fence == "python":
                    paragraph = "\n".join(prose).strip().split("\n\n")[-1]
                    out.append(Snippet(path, start, "\n".join(body) + "\n",
                                       frozenset(_EXTRA.findall(paragraph))))
                fence, prose = None, []
            continue
        if fence is None:
            prose.append(raw)
        else:
            body.append(raw)
    return out


PYTHON = [s for p in PAGES for s in python_blocks(p, p.read_text(encoding="utf-8"))]


def test_the_parser_reads_python_blocks_and_their_extras():
    md = ("Plain:\n\n```python\nx = 1\n```\n\nNeeds the `sim` extra\n(MuJoCo):\n\n"
          "```python\nimport mujoco\n```\n```bash\nls\n```\n")
    a, b = python_blocks(Path("x.md"), md)
    assert (a.line, a.code, a.extras) == (3, "x = 1\n", frozenset())
    assert (b.line, b.code, b.extras) == (10, "import mujoco\n", frozenset({"sim"}))
    assert b.imports() == {"mujoco"}


def test_the_pages_have_python_blocks():
    pages = {s.path.name for s in PYTHON}
    assert {"README.md", "viewer.md", "simulate.md", "hardware.md", "python.md"} <= pages, pages


@pytest.mark.parametrize("snippet", PYTHON, ids=lambda s: f"{s.path.stem}:L{s.line}")
def test_every_snippet_names_the_extras_it_imports(snippet):
    for extra, modules in EXTRA_MODULES.items():
        if snippet.imports() & modules:
            assert extra in snippet.extras, (
                f"{snippet.where} imports {sorted(snippet.imports() & modules)}: the paragraph "
                f"above it must say it needs the `{extra}` extra")


@pytest.mark.slow
@pytest.mark.parametrize("snippet", PYTHON, ids=lambda s: f"{s.path.stem}:L{s.line}")
def test_python_snippet_runs_verbatim(snippet, tmp_path, monkeypatch):
    import matplotlib
    matplotlib.use("Agg")
    for extra in snippet.extras:
        for module in EXTRA_MODULES.get(extra, ()):
            if module in snippet.imports():
                pytest.importorskip(module, reason=f"{snippet.where} needs the `{extra}` extra")
    if "save_png" in snippet.code and find_chromium() is None:
        if os.environ.get("FIN_REQUIRE_BROWSER") == "1":
            pytest.fail(f"{snippet.where} needs Chromium, and FIN_REQUIRE_BROWSER=1")
        pytest.skip(f"{snippet.where} needs Chromium, which is missing")
    monkeypatch.chdir(tmp_path)
    exec(compile(snippet.code, snippet.where, "exec"), {"__name__": "__snippet__"})


# -- the README as a front door ---------------------------------------------------------------
TOUR = ("The closed loop", "The scenarios", "Forces", "The workspace", "The viewer",
        "Simulation", "The real servos")


def test_the_readme_is_a_short_front_door():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    assert "spatial parallel\nmechanism (SPM)" in text or "spatial parallel mechanism (SPM)" in text
    assert '**"3R-DoF"**' in text
    tour = text.split("## A five-minute tour", 1)[1].split("\n## ", 1)[0]
    steps = re.split(r"\n\*\*(" + "|".join(TOUR) + r")\.\*\*", tour)[1:]
    assert [steps[i] for i in range(0, len(steps), 2)] == list(TOUR)
    for name, body in zip(steps[::2], steps[1::2]):  # one command and one snippet per step
        assert body.count("```bash") == 1 and body.count("```python") == 1, name
        assert re.search(r"\]\(docs/\w+\.md\)", body), name
    # the test command CI runs: one line, installing the test extra
    block = text.split("<!-- test-command -->", 1)[1].split("<!-- /test-command -->", 1)[0]
    (command,) = [ln for ln in block.strip().splitlines() if not ln.startswith("```")]
    assert 'pip install ".[test]"' in command and "python -m pytest" in command
    assert "mkdocs" in text and "check_urdf" in text and "liburdfdom-tools" in text
