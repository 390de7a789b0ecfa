"""Every measured time of the documentation is on the speed page (docs/speed.md), with the command
that made it, the machine and its load; the other pages link to it. A page other than that one
fails here when a line of it speaks as a measured time does: a load average, a wall clock or wall
time, a CPU time, something that "took" so long, a real-time factor or candidates per second."""

from __future__ import annotations

import re

import pytest

from docs_pages import DOCS, PAGES, rel

SPEED = DOCS / "speed.md"
#: the words of a measured time (case-insensitive); " took " as a word
TIMING = re.compile(r"load average|wall clock|wall time|cpu time|\btook\b|real-time factor"
                    r"|candidates per second", re.IGNORECASE)


def timings(text: str) -> list[tuple[int, str]]:
    """The lines of ``text`` that state a measured time: (1-based line number, the line)."""
    return [(i, line) for i, line in enumerate(text.splitlines(), start=1) if TIMING.search(line)]


def test_the_words_of_a_time_are_found():
    text = ("The fin closes its loop.\nOne run took 5.6 s.\nLoad Average 4.3\n"
            "a real-time factor of 0.9\nthe CPU Time of it\n")
    assert timings(text) == [(2, "One run took 5.6 s."), (3, "Load Average 4.3"),
                             (4, "a real-time factor of 0.9"),
                             (5, "the CPU Time of it")]
    assert timings("It undertook it; mistook it; the wall clock\n") == [
        (1, "It undertook it; mistook it; the wall clock")]
    assert timings("It undertook it; mistook it.\n60 Candidates per second\n") == [
        (2, "60 Candidates per second")]


def test_the_speed_page_is_where_the_times_are():
    assert SPEED in PAGES
    assert timings(SPEED.read_text(encoding="utf-8")), "docs/speed.md states no time any more"


@pytest.mark.parametrize("path", [p for p in PAGES if p != SPEED], ids=rel)
def test_no_page_but_the_speed_page_states_a_time(path):
    found = timings(path.read_text(encoding="utf-8"))
    assert not found, (f"{rel(path)} states a measured time; move it to docs/speed.md with its "
                       "command, machine and load, and link to it:\n"
                       + "\n".join(f"{rel(path)}:{i}: {line}" for i, line in found))
