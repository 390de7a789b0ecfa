"""`fin-kinematics ros` end to end in a ROS 2 graph of three processes (the node, a publisher of
servo_states at 200 Hz, a recorder of joint_states), in a loopback-only network namespace
(`unshare -n`): every good message comes back once, at its stamp, with the passive joints of
Fin.solve (1e-12) and a closed loop (the ball joint's frames meet within 1e-9 m); the bad ones
(unknown name, NaN, a servo missing, a limit broken) are skipped and each kind logged once; the
URDF arrives on robot_description. Latency (arrival - stamp) is printed, never asserted.

Skipped when the ROS wheels (extra [ros]) or `unshare -n` are missing, unless FIN_REQUIRE_ROS=1.
The pure part (servo angles -> every joint, bad input refused) is tested without ROS.
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fin_kinematics as fk
from fin_kinematics.errors import FinError, FinValueError, LimitError
from fin_kinematics.paths import MANTA_URDF_PATH, URDF_PATH
from fin_kinematics.ros.joint_states import JointStateSolver, problem
from fin_kinematics.scenarios import scenario

HERE = Path(__file__).resolve().parent
RATE = 200.0  # Hz


def _moving_joints(urdf: Path) -> set[str]:
    return {j.get("name") for j in ET.parse(urdf).getroot().findall("joint")
            if j.get("type") != "fixed"}


def _closure_gap(fin, positions: dict[str, float], prefix: str = "") -> float:
    """|ball_m - ball_n| [m] with the published joints in the fin's open tree."""
    q = fin.configuration(**{n: positions[prefix + m] for n, m in (
        ("theta_1", "theta_1"), ("theta_5", "theta_5"), ("theta_2", "theta_2"),
        ("dz_3", "dz_3"), ("dz_4", "dz_4"), ("spin", "dz_4_spin"))},
        psi=3 * positions[prefix + "psi_1"])
    return float(np.linalg.norm(fin.frame_position(q, "ball_m") - fin.frame_position(q, "ball_n")))


# -- without ROS -----------------------------------------------------------------------------------
def test_solver_publishes_every_moving_joint_of_the_urdf_closed():
    fin = fk.load()
    solver = JointStateSolver({"": fin})
    assert set(solver.joint_names) == _moving_joints(URDF_PATH)
    values = dict(zip(solver.joint_names, solver.solve(["psi", "theta_1", "theta_5"],
                                                       [0.3, 0.4, 0.7])))
    s = fin.solve(0.4, 0.7, 0.3)
    assert (values["theta_2"], values["dz_3"], values["dz_4"]) == (s.theta_2, s.dz_3, s.dz_4)
    assert values["psi_1"] == values["psi_2"] == values["psi_3"] == pytest.approx(0.1, abs=1e-15)
    assert _closure_gap(fin, values) < 1e-9
    robot = fk.load_robot()
    solver = JointStateSolver({"left_": robot.left, "right_": robot.right})
    assert set(solver.joint_names) == _moving_joints(MANTA_URDF_PATH)


@pytest.mark.parametrize("names, positions, kind", [
    (["theta_1", "theta_5", "psi", "tail"], [0.1, 0.2, 0.0, 0.0], "unknown joint name"),
    (["theta_1", "theta_5"], [0.1, 0.2], "servo missing"),
    (["theta_1", "theta_5", "psi"], [0.1, math.nan, 0.0], "not finite"),
    (["theta_1", "theta_5", "psi"], [0.1, 0.2], "names and positions differ in number"),
    (["theta_1", "theta_1", "theta_5", "psi"], [0.1, 0.1, 0.2, 0.0], "repeated joint name"),
    (["theta_1", "theta_5", "psi"], [3.0, 3.1, 0.0], "limit theta_1 broken"),
])
def test_solver_refuses_bad_messages_whole(names, positions, kind):
    solver = JointStateSolver({"": fk.load()})
    with pytest.raises(FinError) as e:
        solver.solve(names, positions)
    assert problem(e.value) == kind
    if kind == "limit theta_1 broken":
        assert isinstance(e.value, LimitError)
    else:
        assert isinstance(e.value, FinValueError)


def test_the_manta_is_solved_whole_or_not_at_all():
    robot = fk.load_robot()
    solver = JointStateSolver({"left_": robot.left, "right_": robot.right})
    names = [p + n for p in ("left_", "right_") for n in ("theta_1", "theta_5", "psi")]
    good = solver.solve(names, [0.2, 0.5, 0.0, 0.3, 0.4, 0.1])
    assert len(good) == 18
    with pytest.raises(LimitError):  # the right fin breaks theta_1: the left one is not sent
        solver.solve(names, [0.2, 0.5, 0.0, 3.0, 3.1, 0.0])
    with pytest.raises(FinValueError, match="lacks 'right_theta_1'"):
        solver.solve(names[:3] + names[4:], [0.2, 0.5, 0.0, 0.4, 0.1])


def test_cli_without_the_ros_extra_says_so_in_one_line(tmp_path):
    """A Python without rclpy (it is hidden): one line on stderr naming the extra, exit 2."""
    blocker = tmp_path / "sitecustomize.py"
    blocker.write_text("import sys\nsys.modules['rclpy'] = None\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(HERE.parent)]))
    out = subprocess.run([sys.executable, "-m", "fin_kinematics", "ros"], capture_output=True,
                         text=True, env=env, timeout=120)
    assert out.returncode == 2
    assert out.stdout == ""
    assert out.stderr.splitlines() == [
        "fin-kinematics ros: error: needs ROS 2's Python side (rclpy is not installed): "
        "pip install 'fin-kinematics[ros]'"]


def test_cli_refuses_a_urdf_that_is_not_there(tmp_path):
    out = subprocess.run([sys.executable, "-m", "fin_kinematics", "ros", "--urdf",
                          str(tmp_path / "nope.urdf")], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.splitlines() == [
        f"fin-kinematics ros: error: --urdf {str(tmp_path / 'nope.urdf')!r} is not a file"]


# -- in a ROS 2 graph ------------------------------------------------------------------------------
def _require_graph():
    required = os.environ.get("FIN_REQUIRE_ROS") == "1"

    def missing(why):
        if required:
            pytest.fail(f"{why}, and FIN_REQUIRE_ROS=1")
        pytest.skip(why)

    try:
        import rclpy  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
    except ImportError:
        missing("the ROS 2 wheels (extra [ros]) are not installed")
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        missing("unshare or ip is not installed")
    probe = subprocess.run(["unshare", "-n", "ip", "link", "set", "lo", "up"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        missing(f"no loopback-only network namespace here (unshare -n: "
                f"{probe.stderr.strip()})")


def _run_graph(folder: Path, messages: list[dict], node_args: list[str]) -> tuple[dict, dict, str]:
    """Node, recorder and publisher in one fresh network namespace; (record, sent, node log)."""
    (folder / "input.json").write_text(json.dumps({"rate": RATE, "messages": messages}))
    py, graph = sys.executable, str(HERE / "ros_graph.py")
    node = " ".join([py, "-m", "fin_kinematics", "ros", *node_args])
    # whatever fails, the node and the recorder are stopped (trap), and each exit status is told
    script = (f"ip link set lo up || exit 3\n"
              f"{node} > '{folder}/node.out' 2> '{folder}/node.log' & NODE=$!\n"
              f"{py} {graph} record '{folder}' & RECORDER=$!\n"
              f"trap 'kill -INT $NODE 2>/dev/null; kill $RECORDER 2>/dev/null' EXIT\n"
              f"{py} {graph} publish '{folder}'; PUBLISHER_RC=$?\n"
              f"wait $RECORDER; RECORDER_RC=$?\n"
              f"kill -INT $NODE; wait $NODE; NODE_RC=$?\n"
              f"trap - EXIT\n"
              f"echo publisher $PUBLISHER_RC recorder $RECORDER_RC node $NODE_RC\n"
              f"[ $PUBLISHER_RC = 0 ] && [ $RECORDER_RC = 0 ] && [ $NODE_RC = 130 ]\n")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID="42",
               ROS_LOG_DIR=str(folder / "log"), RMW_IMPLEMENTATION="rmw_fastrtps_cpp",
               PYTHONPATH=os.pathsep.join(filter(None, [str(HERE.parent),
                                                        os.environ.get("PYTHONPATH")])))
    graph_run = subprocess.Popen(["unshare", "-n", "bash", "-c", script], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True, env=env,
                                 start_new_session=True)
    try:
        stdout, stderr = graph_run.communicate(timeout=300)
    except subprocess.TimeoutExpired:  # stop this graph's own processes (its session) and fail
        os.killpg(graph_run.pid, signal.SIGKILL)
        stdout, stderr = graph_run.communicate()
        pytest.fail(f"the ROS graph did not finish in 300 s:\n{stdout}\n{stderr}")
    log = (folder / "node.log").read_text() if (folder / "node.log").exists() else ""
    out = (folder / "node.out").read_text() if (folder / "node.out").exists() else ""
    assert graph_run.returncode == 0, f"graph failed:\n{stdout}\n{stderr}\nnode:\n{log}{out}"
    # Ctrl-C ends the node as it ends every command: its report, then one line and exit 130
    assert log.strip().splitlines()[-1] == "fin-kinematics ros: interrupted", log
    log += out
    return (json.loads((folder / "record.json").read_text()),
            json.loads((folder / "sent.json").read_text()), log)


def _latency_report(record: dict, sent: dict, what: str) -> None:
    latency = np.array([m["received"] - m["stamp"] for m in record["joint_states"]]) * 1e-6
    gaps = np.diff(np.array(sent["stamps"])) * 1e-6
    print(f"\n{what}: {len(record['joint_states'])} joint_states in {sent['seconds']:.2f} s; "
          f"latency (arrival - stamp) median {np.median(latency):.2f} ms, "
          f"p99 {np.percentile(latency, 99):.2f} ms, max {latency.max():.2f} ms; input period "
          f"median {np.median(gaps):.2f} ms, max {gaps.max():.2f} ms")


def _servos(names, values):
    return {"name": list(names), "position": [None if math.isnan(v) else float(v)
                                              for v in values]}


@pytest.mark.slow
def test_node_in_a_ros_graph_solves_every_message_at_200_hz(tmp_path):
    _require_graph()
    fin = fk.load()
    t = scenario(2).solve(fin, rate=RATE)  # CPG, 3-DoF: all three servos move
    n = min(len(t), 600)
    servo = ("theta_1", "theta_5", "psi")
    good = [_servos(servo, (t.theta_1[i], t.theta_5[i], t.psi[i])) for i in range(n)]
    bad = {  # each kind twice: logged once, skipped both times
        "unknown joint name": _servos(("theta_1", "theta_5", "psi", "tail"), (0.1, 0.2, 0, 0)),
        "not finite": _servos(servo, (0.1, math.nan, 0.0)),
        "servo missing": _servos(("theta_1", "theta_5"), (0.1, 0.2)),
        "limit theta_1 broken": _servos(servo, (3.0, 3.1, 0.0)),
    }
    messages, is_good = [], []
    for i, m in enumerate(good):
        messages.append(m)
        is_good.append(True)
        if i % 75 == 25:
            messages.append(list(bad.values())[(i // 75) % len(bad)])
            is_good.append(False)
    assert sum(not g for g in is_good) == 2 * len(bad)

    record, sent, log = _run_graph(tmp_path, messages, [])
    _latency_report(record, sent, "fin")
    print(log.strip().splitlines()[-1])

    assert record["robot_description"] == [URDF_PATH.read_text()]
    stamps = sent["stamps"]
    assert len(set(stamps)) == len(stamps) == len(messages)
    received = {m["stamp"]: m for m in record["joint_states"]}
    assert len(received) == len(record["joint_states"])  # none twice
    # none dropped, none half-solved: exactly the good ones, each at its stamp
    assert set(received) == {s for s, g in zip(stamps, is_good) if g}
    worst_passive, worst_gap = 0.0, 0.0
    for stamp, m, g in zip(stamps, messages, is_good):
        if not g:
            continue
        out = received[stamp]
        assert set(out["name"]) == _moving_joints(URDF_PATH)
        values = dict(zip(out["name"], out["position"]))
        theta_1, theta_5, psi = m["position"]
        s = fin.solve(theta_1, theta_5, psi)
        worst_passive = max(worst_passive, abs(values["theta_2"] - s.theta_2),
                            abs(values["dz_3"] - s.dz_3), abs(values["dz_4"] - s.dz_4),
                            abs(values["dz_4_spin"] - s.spin))
        assert (values["theta_1"], values["theta_5"]) == (theta_1, theta_5)
        assert values["psi_1"] == values["psi_2"] == values["psi_3"]
        assert 3 * values["psi_1"] == pytest.approx(psi, abs=1e-15)
        worst_gap = max(worst_gap, _closure_gap(fin, values))
    print(f"passive joints vs Fin.solve: worst {worst_passive:.3g}; loop gap of the published "
          f"joints: worst {worst_gap:.3g} m")
    assert worst_passive <= 1e-12
    assert worst_gap <= 1e-9
    # each kind of bad input logged once, all counted
    warnings = [line for line in log.splitlines() if "skipped a servo_states message" in line]
    assert len(warnings) == len(bad), log
    for needle in ("unknown joint name(s) 'tail'", "theta_5 = nan rad is not a finite number",
                   "lacks 'psi'", "theta_1"):
        assert sum(needle in w for w in warnings) >= 1, (needle, warnings)
    assert f"published {len(good)} joint_states, skipped {len(messages) - len(good)}" in log


@pytest.mark.slow
def test_node_in_a_ros_graph_solves_the_manta(tmp_path):
    _require_graph()
    robot = fk.load_robot()
    names = [p + n for p in ("left_", "right_") for n in ("theta_1", "theta_5", "psi")]
    rng = np.random.default_rng(7)
    messages, expected = [], []
    for _ in range(100):
        t1, d, psi = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3)
        values = (t1, t1 + d, psi, -t1, -t1 + d, psi / 2)
        messages.append(_servos(names, values))
        expected.append(values)
    record, sent, log = _run_graph(tmp_path, messages, ["--robot"])
    _latency_report(record, sent, "manta")
    print(log.strip().splitlines()[-1])
    assert record["robot_description"] == [MANTA_URDF_PATH.read_text()]
    received = {m["stamp"]: m for m in record["joint_states"]}
    assert set(received) == set(sent["stamps"])
    worst = 0.0
    for stamp, v in zip(sent["stamps"], expected):
        out = dict(zip(received[stamp]["name"], received[stamp]["position"]))
        assert set(out) == _moving_joints(MANTA_URDF_PATH)
        for prefix, fin, (t1, t5, psi) in (("left_", robot.left, v[:3]),
                                           ("right_", robot.right, v[3:])):
            s = fin.solve(t1, t5, psi)
            worst = max(worst, *(abs(out[prefix + n] - getattr(s, n))
                                 for n in ("theta_2", "dz_3", "dz_4")))
            assert _closure_gap(fin, out, prefix) <= 1e-9
    assert worst <= 1e-12
