"""standup send over the real qi protocol, against the simulated NAO on loopback."""

import json

import numpy as np
import pytest

from standup.cli import main
from standup.model import SagittalModel
from standup.robot_client import parse_robot_address
from standup.route import write_route_csv
from standup.routines import stock_routine
from standup.sensor_log import read_sensor_log
from simrobot_helpers import qi_client, received, shared_sim_robot, sim_robot_process  # noqa: F401  (fixtures)

LEG_PITCH = [s + j for s in "LR" for j in ("HipPitch", "KneePitch", "AnklePitch")]
CARRIED = ["LHipYawPitch", "LHipRoll", "LAnkleRoll", "RHipRoll", "RAnkleRoll"]


@pytest.fixture(scope="module")
def model():
    return SagittalModel()


@pytest.mark.parametrize("address", ["192.168.1.10", "192.168.1.10:9559", "http://nao.local:9559",
                                     "tcp://nao.local", "tcp://nao.local:0", "tcp://:9559", "nao.local"])
def test_anything_but_an_explicit_tcp_address_is_refused(model, tmp_path, address):
    path = tmp_path / "stock.csv"
    write_route_csv(path, stock_routine(model))
    assert main(["send", str(path), "--robot", address, "--dry-run"]) == 2


def test_explicit_addresses_are_accepted():
    for a in ("tcp://192.168.1.10:9559", "tcp://nao.local:9559", "tcp://127.0.0.1:1"):
        assert parse_robot_address(a) == a


@pytest.mark.slow
def test_dry_run_prints_the_calls_and_sends_nothing(model, tmp_path, capsys, shared_sim_robot):
    url, session = shared_sim_robot
    before = len(received(session))
    path = tmp_path / "stock.csv"
    write_route_csv(path, stock_routine(model))
    assert main(["send", str(path), "--robot", url, "--dry-run", "--record", str(tmp_path / "log.csv")]) == 0
    out = capsys.readouterr().out
    assert "ALMotion.angleInterpolation" in out and "goToPosture('Crouch'" in out and "400 samples" in out
    assert len(received(session)) == before
    assert not (tmp_path / "log.csv").exists()


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["limit", "fast", "zmp", "start", "nan"])
def test_a_route_that_fails_its_checks_is_never_sent(model, tmp_path, shared_sim_robot, kind):
    url, session = shared_sim_robot
    before = len(received(session))
    route = stock_routine(model)
    if kind == "limit":
        route.q[:, 1] -= 0.3 * np.exp(-((route.t - 3.5) / 0.2) ** 2)
    elif kind == "fast":
        route = stock_routine(model, duration_s=0.3)
    elif kind == "zmp":
        route.q[:, 0] -= 0.45 * (route.t / route.t[-1]) ** 3
    elif kind == "start":
        route.q[:5, 1] -= 0.2
    path = tmp_path / "bad.csv"
    write_route_csv(path, route)
    if kind == "nan":
        rows = path.read_text().splitlines()
        rows[200] = "1.99,nan,0.5,-0.4"
        path.write_text("\n".join(rows) + "\n")
    log = tmp_path / "log.csv"
    assert main(["send", str(path), "--robot", url, "--record", str(log)]) == 1
    assert main(["export", str(path), "--format", "naoqi-json", "--out", str(tmp_path / "x.json")]) == 1
    assert len(received(session)) == before
    assert not log.exists() and not (tmp_path / "x.json").exists()


@pytest.mark.slow
def test_send_record_over_qi_records_400_samples_that_analyze_log_reads(model, tmp_path, sim_robot_process, capsys):
    url = sim_robot_process
    route = stock_routine(model)
    path = tmp_path / "stock.csv"
    write_route_csv(path, route)
    log_path = tmp_path / "log.csv"
    assert main(["send", str(path), "--robot", url, "--record", str(log_path)]) == 0
    out = capsys.readouterr().out

    with qi_client(url) as session:
        got = received(session)
    assert [r[0] for r in got] == ["goToPosture Crouch", "angleInterpolation"]
    names = got[1][1]
    assert set(LEG_PITCH) <= set(names) and set(CARRIED) <= set(names)
    assert all(len(k) == len(route.t) - 1 for k in got[1][2])

    log = read_sensor_log(log_path)
    assert "recorded 400 samples" in out and "repeated sample" not in out
    assert len(log.t) == 400
    assert 3.99 <= log.t[-1] < 4.5  # one sample every 10 ms from the first; a stall only delays
    # The robot ended where the route ends: NAO's Stand (legs averaged, NAO angles).
    stand = model.posture_extras["naoqi"]["stand"]
    assert log.position()[-1] == pytest.approx([stand["AnklePitch"], stand["KneePitch"], stand["HipPitch"]], abs=0.01)
    assert np.all(log.current() > 0)
    header = log_path.read_text().splitlines()[0].split(",")
    assert "Device/SubDeviceList/LKneePitch/ElectricCurrent/Sensor/Value" in header
    assert "Device/SubDeviceList/RHipPitch/Position/Actuator/Value" in header

    out_dir = tmp_path / "analysis"
    # A loaded test machine can stall the recording client for tens of ms; allow such gaps here.
    lenient = tmp_path / "gaps.toml"
    lenient.write_text("[sensor_log]\nmax_gap_s = 2.0\n")
    assert main(["analyze-log", str(log_path), "--out", str(out_dir), "--config", str(lenient)]) == 0
    metrics = json.loads(next(out_dir.glob("*.json")).read_text())
    assert "joints" in json.dumps(metrics)


def test_sim_robot_refuses_a_listen_address_that_is_not_tcp():
    assert main(["sim-robot", "--listen", "127.0.0.1:9559"]) == 2


@pytest.mark.slow
def test_unreachable_robot_is_bad_input_and_nothing_is_recorded(model, tmp_path):
    import socket

    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    path = tmp_path / "stock.csv"
    write_route_csv(path, stock_routine(model))
    log = tmp_path / "log.csv"
    assert main(["send", str(path), "--robot", f"tcp://127.0.0.1:{port}", "--record", str(log)]) == 2
    assert not log.exists()
