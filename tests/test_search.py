"""The search: it finds a known front, keeps limit breakers off the front, resumes without loss
or double counting, gives the same front on local processes and on a Dask cluster for the same
seed, survives a worker's death at the cost of its batch, and refuses bad input in one line."""

import csv
import math
import subprocess
import sys

import pytest

from fin_kinematics.search.backends import DaskCluster, InProcess, LocalProcesses
from fin_kinematics.search.engine import RESULTS, run_search, write_front
from fin_kinematics.search.problems import KnownFront


def _run(tmp, backend, budget=160, seed=3, problem=None, name="run"):
    out = tmp / name
    out.mkdir(exist_ok=True)
    problem = problem or KnownFront()
    r = run_search(problem, budget=budget, out=out, backend=backend, seed=seed, pop_size=16)
    write_front(out / "front.csv", r, problem)
    return r, out


def test_finds_the_known_front_and_keeps_limit_breakers_off_it(tmp_path):
    r, _ = _run(tmp_path, InProcess(), budget=800)
    assert r.front, "no front"
    # on the known front f2 = 1 - sqrt(f1), f1 in [0.2, 1] (x >= 0.2 is the constraint)
    assert max(abs(x["f2"] - KnownFront.front(x["f1"])) for x in r.front) < 0.03
    assert min(x["f1"] for x in r.front) < 0.25 and max(x["f1"] for x in r.front) > 0.95
    # candidates that break the constraint were evaluated, and none is on the front
    assert any(row["g_x"] > 0 for row in r.rows)
    assert all(x["g_x"] <= 0 for x in r.front) and all(x["x"] >= 0.2 for x in r.front)


def test_resume_gives_the_uninterrupted_front(tmp_path):
    whole, whole_dir = _run(tmp_path, InProcess(), name="whole")
    part_dir = tmp_path / "part"
    part_dir.mkdir()
    lines = (whole_dir / RESULTS).read_text().splitlines(keepends=True)
    # interrupted after 70 candidates, in the middle of writing the 71st row
    (part_dir / RESULTS).write_text("".join(lines[:71]) + lines[71][:15])
    resumed, _ = _run(tmp_path, InProcess(), name="part")
    assert resumed.reused == 70 and resumed.evaluated == 160 - 70
    assert (part_dir / "front.csv").read_bytes() == (whole_dir / "front.csv").read_bytes()
    rows = list(csv.reader(open(part_dir / RESULTS)))[1:]
    keys = [(r[0], r[1]) for r in rows]
    assert len(keys) == 160 == len(set(keys))  # nothing lost, nothing counted twice
    assert sorted(rows) == sorted(list(csv.reader(open(whole_dir / RESULTS)))[1:])


@pytest.mark.slow
def test_a_cluster_gives_the_local_front_byte_for_byte(tmp_path):
    distributed = pytest.importorskip("distributed")
    local, local_dir = _run(tmp_path, LocalProcesses(2), name="local")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            backend = DaskCluster(client)
            dask, dask_dir = _run(tmp_path, backend, name="dask")
    assert (dask_dir / "front.csv").read_bytes() == (local_dir / "front.csv").read_bytes()
    assert len(local.front) > 3


def _evaluations(tally) -> int:
    return len(tally.read_text().splitlines())


#: Candidates per batch in these runs: a population of 16 over twice the 2 workers.
BATCH = 4


@pytest.mark.slow
def test_a_dead_worker_costs_only_its_batch(tmp_path):
    marker, tally = tmp_path / "died", tmp_path / "tally"
    backend = LocalProcesses(2)
    r, out = _run(tmp_path, backend, problem=KnownFront(die_once=str(marker), tally=str(tally)),
                  name="dies")
    assert marker.exists(), "no worker died"
    assert backend.restarts == 1
    # evaluated twice: the dead batch's candidates evaluated before the death, and the batch the
    # other worker was running (loky restarts every worker when one dies)
    assert 160 <= _evaluations(tally) <= 160 + (BATCH - 1) + BATCH
    clean, clean_dir = _run(tmp_path, InProcess(), name="clean")
    assert (out / "front.csv").read_bytes() == (clean_dir / "front.csv").read_bytes()
    assert len(r.rows) == 160 and r.evaluated == 160


@pytest.mark.slow
def test_a_dead_dask_worker_costs_only_its_batch(tmp_path):
    distributed = pytest.importorskip("distributed")
    marker, tally = tmp_path / "died", tmp_path / "tally"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            backend = DaskCluster(client)
            r, out = _run(tmp_path, backend,
                          problem=KnownFront(die_once=str(marker), tally=str(tally)), name="dies")
            # the nanny starts the dead worker's process again
            from fin_kinematics.search.backends import wait_for_workers
            wait_for_workers(client, 2)
    assert marker.exists(), "no worker died"
    # results already fetched are not computed again when their worker dies: only the dead
    # batch's candidates evaluated before the death are evaluated twice
    assert 160 <= _evaluations(tally) <= 160 + BATCH - 1
    clean, clean_dir = _run(tmp_path, InProcess(), name="clean")
    assert (out / "front.csv").read_bytes() == (clean_dir / "front.csv").read_bytes()
    rows = list(csv.reader(open(out / RESULTS)))[1:]
    assert len(rows) == 160 == len({(row[0], row[1]) for row in rows}) and r.evaluated == 160
    assert sorted(rows) == sorted(list(csv.reader(open(clean_dir / RESULTS)))[1:])


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", "search", *args],
                          capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("space, message", [
    ("[design]\nL7_mm = [90, 120]\n", "unknown design variable"),
    ("[design]\nL1_mm = [90, 3000]\n", "L1"),
    ("[design]\nL1 = [0.09, 0.12]\n", "write L1_mm"),
    ("[gait]\nk = [0.2, 1.5]\n", "k = [0.2, 1.5]"),
    ("[walk]\nf_Hz = 1\n", "unknown table"),
])
def test_bad_space_is_one_line_exit_2_and_nothing_written(tmp_path, space, message):
    path = tmp_path / "space.toml"
    path.write_text(space)
    out = tmp_path / "out"
    res = _cli("--space", str(path), "--budget", "8", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and message in res.stderr, res.stderr
    assert not out.exists()


@pytest.mark.slow
def test_unknown_objective_and_unreachable_scheduler_are_refused(tmp_path):
    out = tmp_path / "out"
    res = _cli("--objectives", "thrust_per_Wh", "--budget", "8", "--out", str(out),
               cwd=tmp_path)
    assert res.returncode == 2 and "unknown objective 'thrust_per_Wh'" in res.stderr
    res = _cli("--scheduler", "tcp://127.0.0.1:9", "--budget", "8", "--out", str(out),
               cwd=tmp_path)
    assert res.returncode == 2 and "no Dask scheduler answers" in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("objectives, message", [
    ("cost_of_transport,cost_of_transport", "objective 'cost_of_transport' is given twice"),
    ("cost_of_transports", "valid: P_plus"),
])
def test_bad_swim_objectives_are_one_line_exit_2(tmp_path, objectives, message):
    out = tmp_path / "out"
    res = _cli("--objectives", objectives, "--budget", "8", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 2 and message in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "cost_of_transport" in res.stderr
    assert not out.exists()


def test_the_fin_search_keeps_limit_breakers_off_the_front(tmp_path):
    """A small real search: its front holds only candidates inside every limit, and each front
    row's objectives are those of the candidate evaluated again from its variables."""
    from fin_kinematics.search.candidate import FinProblem
    from fin_kinematics.search.space import read_space

    problem = FinProblem(read_space(), ("water_force_per_W", "torque_peak"))
    r = run_search(problem, budget=16, out=tmp_path, backend=InProcess(), seed=1, pop_size=8)
    assert any(any(row[g] > 0 for g in problem.constraint_columns) for row in r.rows
               if row["status"] == "ok"), "no candidate broke a limit: the check cannot fail"
    for row in r.front:
        assert all(row[g] <= 0 for g in problem.constraint_columns)
    row = r.front[0]
    F, G, status = problem.evaluate([row[c] for c in problem.variable_columns])
    assert status == "ok" and F == [row[c] for c in problem.objective_columns]
    assert all(math.isfinite(f) for f in F)


def test_non_dominated_equals_the_pairwise_definition():
    import numpy as np

    from fin_kinematics.search.engine import non_dominated

    rng = np.random.default_rng(0)
    for m in (1, 2, 3):
        for _ in range(60):
            n = int(rng.integers(1, 50))
            F = rng.integers(0, 6, (n, m)).astype(float)  # ties on purpose
            brute = [i for i in range(n)
                     if not np.any(np.all(F <= F[i], 1) & np.any(F < F[i], 1))]
            assert non_dominated(F) == brute


@pytest.mark.slow
def test_the_command_writes_its_folder_and_resumes_from_it(tmp_path):
    out = tmp_path / "s"
    args = ("--budget", "16", "--pop", "8", "--workers", "1", "--seed", "0", "--out", str(out))
    first = _cli(*args, cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    for name in ("results.csv", "front.csv", "pareto.png", "report.md"):
        assert (out / name).is_file(), name
    front = (out / "front.csv").read_bytes()
    rows = list(csv.DictReader(open(out / "front.csv")))
    assert rows and "water_force_per_W_N_per_W" in rows[0]
    again = _cli(*args, cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "0 evaluated now, 16 read from results.csv" in again.stdout
    assert (out / "front.csv").read_bytes() == front
    if (out / "best").exists():
        assert list((out / "best").glob("*/fin.urdf")) and list((out / "best").glob("*/fin.xml"))


# -- cost of transport: the two-fin robot swimming each candidate ---------------------------------

#: A small space near the paper's design whose cycles keep their limits, at quick gaits (2
#: periods of 0.4-0.5 Hz: 4-5 s of swimming a candidate).
SWIM_SPACE = """
[design]
L1_mm = [100, 108]
H3_mm = [300, 331]
[gait]
f_Hz = [0.4, 0.5]
alpha_max_deg = [30, 40]
beta_max_deg = [15, 20]
k = 0.4
[cycle]
samples = 32
"""


def _swim_problem(names=("thrust_per_W", "cost_of_transport")):
    from fin_kinematics.cli.search import swim_objectives
    from fin_kinematics.search.candidate import FinProblem
    from fin_kinematics.search.space import parse_space, tomllib
    return FinProblem(parse_space(tomllib.loads(SWIM_SPACE)), names, swim_objectives())


def test_cost_of_transport_is_a_direct_swim_of_the_candidate():
    """The objective and its limits against the robot of the candidate's parameters swum by
    hand: Swimmer, the CPG, summarize, the servos' slowdown and torque limits."""
    from fin_kinematics.compliant import CompliantJoint
    from fin_kinematics.dynamics.cycles import cpg_cycles
    from fin_kinematics.robot import Robot, load_robot
    from fin_kinematics.servos import load_servos
    from fin_kinematics.swim.blade_water import BladeWater
    from fin_kinematics.swim.gait import Gait
    from fin_kinematics.swim.measures import summarize
    from fin_kinematics.swim.servo_limits import slowdown
    from fin_kinematics.swim.swimmer import Swimmer

    problem = _swim_problem()
    x = [0.5 * (lo + hi) for lo, hi in zip(*problem.bounds)]
    F, G, status = problem.evaluate(x)
    assert status == "ok"
    design, gait = problem.si(x)
    robot = Robot.from_parameters(design)
    swimmer = Swimmer(robot, BladeWater(robot))
    f = gait["f"]
    motion = cpg_cycles(f, gait["alpha_max"], gait["beta_max"], 1, round(100 / f))
    run = swimmer.run(Gait(motion, gait["k"]), 2 / f, 100.0)
    servos, wire = load_servos(), CompliantJoint.from_parameters(robot.params)
    s = summarize(run, servos, wire)
    assert s.steady and s.window == pytest.approx(1 / f, rel=1e-12)
    assert s.mass != pytest.approx(Swimmer(load_robot()).mass, rel=1e-6)  # the candidate's robot
    cols = problem.constraint_columns
    g = dict(zip(cols, G))
    assert abs(s.speed) >= 1e-3
    assert F[1] == pytest.approx(s.cost_of_transport, rel=1e-12, abs=0)
    assert g["g_swim_moving"] == pytest.approx((1e-3 - abs(s.speed)) / 1e-3, rel=1e-12)
    assert g["g_swim_servo_rate"] == pytest.approx(slowdown(run.fins, servos, wire)[0] - 1,
                                                   abs=1e-12)
    peak = max(v / servos[k.split("_", 1)[1]].torque_limit_Nm for k, v in s.torque_peak.items())
    assert g["g_swim_servo_torque"] == pytest.approx(peak - 1, rel=1e-12)


def test_cost_of_transport_is_not_swum_on_a_limit_breaker():
    from fin_kinematics.cli.search import swim_objectives
    from fin_kinematics.search.candidate import CONSTRAINTS, FinProblem
    from fin_kinematics.search.space import read_space

    # the fastest, widest gait of the default space breaks a servo limit over its cycle
    wide = FinProblem(read_space(), ("cost_of_transport",), swim_objectives())
    assert wide.constraint_columns == [*CONSTRAINTS, "g_swim_servo_rate", "g_swim_servo_torque",
                                       "g_swim_moving"]
    F, G, status = wide.evaluate(wide.bounds[1])
    base = len(CONSTRAINTS)
    assert status == "ok" and any(g > 0 for g in G[:base])
    assert math.isnan(F[0]) and all(math.isnan(g) for g in G[base:])


def test_a_search_on_cost_of_transport_keeps_only_feasible_swimmers_on_its_front(tmp_path):
    problem = _swim_problem()
    r = run_search(problem, budget=4, out=tmp_path, backend=InProcess(), seed=2, pop_size=4)
    assert r.front, "no front: the check cannot fail"
    assert any(not all(row[g] <= 0 for g in problem.constraint_columns) for row in r.rows), \
        "every candidate is feasible: the check cannot fail"
    for row in r.front:
        assert row["status"] == "ok"
        assert all(row[g] <= 0 for g in problem.constraint_columns)
        assert math.isfinite(row["cost_of_transport_J_per_kg_per_m"])
        assert row["cost_of_transport_J_per_kg_per_m"] > 0


@pytest.mark.slow
def test_cost_of_transport_on_local_processes_and_dask_gives_the_in_process_log(tmp_path):
    """The robot is built in each worker from the candidate (nothing of it is pickled): both
    backends log what the search in this process logs, byte for byte."""
    distributed = pytest.importorskip("distributed")
    problem = _swim_problem()
    logs = {}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            for name, backend in (("here", InProcess()), ("loky", LocalProcesses(2)),
                                  ("dask", DaskCluster(client))):
                out = tmp_path / name
                r = run_search(problem, budget=8, out=out, backend=backend, seed=2, pop_size=4)
                write_front(out / "front.csv", r, problem)
                logs[name] = (sorted((out / RESULTS).read_text().splitlines()),
                              (out / "front.csv").read_bytes())
    assert logs["loky"] == logs["here"] and logs["dask"] == logs["here"]
    assert len(logs["here"][0]) == 9


@pytest.mark.slow
def test_ctrl_c_stops_a_search_on_local_workers_and_it_resumes(tmp_path):
    """Ctrl-C (SIGINT to the command's process group, as a terminal sends it) while two local
    workers run batches: one line, exit 130, no worker left; the log keeps whole rows only, and
    the same command resumes from it."""
    import os
    import signal
    import time

    out = tmp_path / "s"
    args = [sys.executable, "-m", "fin_kinematics", "search", "--budget", "96", "--pop", "16",
            "--workers", "2", "--seed", "4", "--no-winners", "--out", str(out)]
    p = subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    log = out / RESULTS
    t0 = time.monotonic()
    while not (log.is_file() and len(log.read_text().splitlines()) > 8):
        assert p.poll() is None, p.communicate()
        assert time.monotonic() - t0 < 120, "no rows logged in 120 s"
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and err == "fin-kinematics search: interrupted\n", err
    def alive():  # the search's group, less the ended processes init has not reaped yet
        ps = subprocess.run(["ps", "-o", "stat=,args=", "-g", str(p.pid)], capture_output=True,
                            text=True).stdout.splitlines()
        return [line for line in ps if not line.strip().startswith("Z")]
    t0 = time.monotonic()
    while alive() and time.monotonic() - t0 < 10:
        time.sleep(0.1)
    assert not alive(), f"processes left running in the search's group: {alive()}"
    rows = list(csv.reader(open(log)))
    assert all(len(r) == len(rows[0]) for r in rows)
    kept = len(rows) - 1
    assert 8 <= kept < 96 and not (out / "front.csv").exists()
    again = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{96 - kept} evaluated now, {kept} read from" in again.stdout, again.stdout
