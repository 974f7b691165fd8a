"""NAOqi export: angleInterpolation arguments for NAO's joints, JSON and a robot-side script."""

import json
import subprocess
import sys

import numpy as np
import pytest
from simrobot_helpers import qi_client, received, sim_robot_process  # noqa: F401  (fixture)

from standup.cli import main
from standup.evaluate.routines import stock_routine
from standup.model.route import write_route_csv
from standup.model.sagittal import SagittalModel


@pytest.fixture(scope="module")
def model():
    return SagittalModel()


def export_json(tmp_path, route_path):
    out = tmp_path / "out.json"
    assert main(["export", str(route_path), "--format", "naoqi-json", "--out", str(out)]) == 0
    return json.loads(out.read_text())


def test_json_carries_the_route_on_both_legs_and_restores_hip_pitch(model, tmp_path):
    route = stock_routine(model)
    path = tmp_path / "stock.csv"
    write_route_csv(path, route)
    doc = export_json(tmp_path, path)
    names = doc["names"]
    assert doc["isAbsolute"] is True
    assert set(names) == {"LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
                          "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"}
    keys = dict(zip(names, doc["angleLists"]))
    for times in doc["timeLists"]:
        assert times == pytest.approx(route.t[1:].tolist())  # t = 0 is the start posture, not a keyframe
    for side in "LR":
        assert keys[side + "KneePitch"] == pytest.approx(route.q[1:, 1].tolist())
        assert keys[side + "AnklePitch"] == pytest.approx(route.q[1:, 0].tolist())
    nao = model.posture_extras["naoqi"]
    # At the end (Stand) every joint takes NAO's own Stand values from the postures file.
    for side in "LR":
        assert keys[side + "HipPitch"][-1] == pytest.approx(nao["stand"]["HipPitch"], abs=1e-9)
        assert keys[side + "HipRoll"][-1] == pytest.approx(nao["stand"][f"HipRoll_{side}"], abs=1e-9)
        assert keys[side + "AnkleRoll"][-1] == pytest.approx(nao["stand"][f"AnkleRoll_{side}"], abs=1e-9)
    assert keys["LHipYawPitch"][-1] == pytest.approx(nao["stand"]["HipYawPitch"], abs=1e-9)
    # The start posture is NAO's Crouch, HipPitch -0.70 (not the planar -0.877).
    assert doc["start_posture"]["name"] == "Crouch"
    assert doc["start_posture"]["angles"]["LHipPitch"] == pytest.approx(nao["crouch"]["HipPitch"], abs=1e-9)
    # Mid-way the planar hip is HipPitch plus an offset between Crouch's and Stand's.
    off = np.array(route.q[1:, 2]) - np.array(keys["LHipPitch"])
    lo, hi = sorted([model.posture(p)[2] - nao[p]["HipPitch"] for p in ("crouch", "stand")])
    assert np.all(off >= lo - 1e-12) and np.all(off <= hi + 1e-12)


def test_export_refuses_a_failing_route_and_writes_nothing(model, tmp_path):
    route = stock_routine(model, duration_s=0.3)  # far too fast
    path = tmp_path / "fast.csv"
    write_route_csv(path, route)
    out = tmp_path / "out.json"
    assert main(["export", str(path), "--format", "naoqi-json", "--out", str(out)]) == 1
    assert not out.exists()
    assert main(["export", str(path), "--format", "naoqi-py", "--out", str(tmp_path / "x.py")]) == 1
    assert not (tmp_path / "x.py").exists()


def test_python_script_is_standalone_python2_style_naoqi_code(model, tmp_path):
    path = tmp_path / "stock.csv"
    write_route_csv(path, stock_routine(model))
    out = tmp_path / "stand.py"
    assert main(["export", str(path), "--format", "naoqi-py", "--out", str(out)]) == 0
    text = out.read_text()
    assert "from naoqi import ALProxy" in text and "from __future__ import print_function" in text
    assert "standup" not in [line.split()[1] for line in text.splitlines() if line.startswith(("import ", "from "))]
    compile(text, str(out), "exec")
    assert 'f"' not in text and "f'" not in text  # no f-strings (Python 2.7)
    doc = export_json(tmp_path, path)
    ns = {}
    exec(compile(text.replace("from naoqi import ALProxy", "ALProxy = None"), "x", "exec"), ns)
    assert ns["NAMES"] == doc["names"] and ns["ANGLE_LISTS"] == doc["angleLists"] and ns["TIME_LISTS"] == doc["timeLists"]


NAOQI_SHIM = '''
"""Test stand-in for NAOqi's Python SDK: ALProxy over the qi protocol."""
import qi
_sessions = {}
def ALProxy(name, ip, port):
    url = "tcp://%s:%d" % (ip, port)
    if url not in _sessions:
        s = qi.Session()
        s.connect(url)
        _sessions[url] = s
    return _sessions[url].service(name)
'''


@pytest.mark.slow
def test_python_script_plays_the_routine_on_the_simulated_robot(model, tmp_path, sim_robot_process):
    url = sim_robot_process
    path = tmp_path / "stand.csv"
    write_route_csv(path, stock_routine(model, duration_s=1.5))
    out = tmp_path / "stand.py"
    assert main(["export", str(path), "--format", "naoqi-py", "--out", str(out)]) == 0
    (tmp_path / "naoqi.py").write_text(NAOQI_SHIM)
    host, port = url[len("tcp://"):].rsplit(":", 1)
    run = subprocess.run([sys.executable, str(out), host, port], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120, env={"PYTHONPATH": str(tmp_path), "PATH": ""})
    assert run.returncode == 0, run.stderr
    with qi_client(url) as session:
        got = received(session)
        stand = session.service("ALMotion").getAngles(["LKneePitch", "LHipPitch"], True)
    assert [r[0] for r in got] == ["goToPosture Crouch", "angleInterpolation"]
    ns = {}
    exec(compile(out.read_text().replace("from naoqi import ALProxy", "ALProxy = None"), "x", "exec"), ns)
    assert got[1][1] == ns["NAMES"]
    assert np.allclose(got[1][2], ns["ANGLE_LISTS"])
    assert stand == pytest.approx([model.posture_extras["naoqi"]["stand"]["KneePitch"],
                                   model.posture_extras["naoqi"]["stand"]["HipPitch"]], abs=2e-3)


def test_python_script_embeds_any_route_path_as_a_literal_and_the_configured_stiffness(model, tmp_path):
    nasty = tmp_path / 'a"""b\'c\\d é\nimport os; os.system("x")\n.csv'
    write_route_csv(nasty, stock_routine(model))
    config = tmp_path / "soft.toml"
    config.write_text("[send]\nstiffness = 0.8\n")
    out = tmp_path / "stand.py"
    assert main(["export", str(nasty), "--format", "naoqi-py", "--out", str(out), "--config", str(config)]) == 0
    text = out.read_text()
    assert text.isascii()  # Python 2.7 reads it without a coding problem
    ns = {}
    exec(compile(text.replace("from naoqi import ALProxy", "ALProxy = None"), "x", "exec"), ns)
    assert ns["SOURCE"] == str(nasty) and ns["STIFFNESS"] == 0.8
    assert "os.system" not in "".join(line for line in text.splitlines() if not line.startswith("SOURCE = "))
    assert 'motion.setStiffnesses("Body", STIFFNESS)' in text
