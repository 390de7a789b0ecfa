"""The README's figures and tables come from commands anyone can rerun; these tests fail when the
committed outputs or the README's copies of them are stale."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
REPORT = ROOT / "docs" / "report"


@pytest.mark.slow
def test_committed_report_is_what_reproduce_writes(tmp_path):
    from fin_kinematics.study import reproduce
    reproduce(tmp_path)
    fresh = (tmp_path / "summary.md").read_text().replace(f"--out {tmp_path}", "--out docs/report")
    assert fresh == (REPORT / "summary.md").read_text(), (
        "docs/report is stale: run `fin-kinematics reproduce --out docs/report`")


def _row(label: str) -> list[str]:
    section = README.split("## Main job", 1)[1].split("\n## ", 1)[0]
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0].startswith(label):
            return cells[1:]
    raise AssertionError(f"README scenario table has no row {label!r}")


def _numbers(cell: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", cell)]


def test_readme_scenario_table_matches_the_report():
    runs = json.loads((REPORT / "summary.json").read_text())["runs"]
    runs = [runs[f"scenario {i}"] for i in (1, 2, 3, 4)]

    def check(label, values, digits=1):
        for cell, want in zip(_row(label), values):
            got = _numbers(cell)
            want = [round(w, digits) + 0.0 for w in want]
            if got == [0.0] and all(w == 0 for w in want):
                continue
            assert got == want, (label, cell, want)

    check("θ1 [deg]", [(r["joints"]["theta_1"]["min"], r["joints"]["theta_1"]["max"]) for r in runs])
    check("θ5 [deg]", [(r["joints"]["theta_5"]["min"], r["joints"]["theta_5"]["max"]) for r in runs])
    check("dz4 max", [(r["joints"]["dz_4"]["max"],) for r in runs])
    check("ball tilt max", [(r["joints"]["ball_tilt"]["max"],) for r in runs])
    check("tip flap-angle range", [(r["tip"]["flap_angle_range_deg"],) for r in runs])
    check("tip loop opening", [(r["tip"]["opening_mm"],) for r in runs])
    check("area enclosed", [(r["tip"]["area_mm2"],) for r in runs], digits=0)
    check("servo travel", [(r["effort"]["spm_travel_per_cycle_deg"],) for r in runs], digits=0)
    check("RMS servo speed", [(r["effort"]["spm_rms_speed_deg_s"],) for r in runs])


def test_readme_images_exist():
    for path in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README):
        assert (ROOT / path).is_file(), path
