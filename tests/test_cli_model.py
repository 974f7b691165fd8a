"""``standup model``: its tables and JSON, and one clear line (exit 2) for bad URDFs."""

from __future__ import annotations

import json

import pytest

from standup.model.sagittal import bundled_urdf


def test_model_json_reports_mass_and_postures(cli, nao):
    out = cli("model", "--json")
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info["total_mass_kg"] == pytest.approx(nao.total_mass)
    assert info["postures"]["crouch"]["com_z_m"] == pytest.approx(nao.com(nao.posture("crouch"))[1])
    assert [j["name"] for j in info["joints"]] == ["ankle", "knee", "hip"]


def test_model_table_lists_links_joints_and_postures(cli):
    out = cli("model")
    assert out.returncode == 0
    for word in ("foot", "shank", "thigh", "trunk", "ankle", "knee", "hip", "crouch", "stand", "Total mass"):
        assert word in out.stdout


def broken_copy(tmp_path, old, new, name="robot.urdf"):
    text = bundled_urdf().read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    (tmp_path / "robot.postures.toml").write_text(bundled_urdf().with_name("nao_sagittal.postures.toml").read_text())
    return path


def assert_one_line_error(out, *words):
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_missing_file(cli, tmp_path):
    assert_one_line_error(cli("model", "--urdf", tmp_path / "none.urdf"), "none.urdf", "no such")


def test_malformed_xml(cli, tmp_path):
    path = broken_copy(tmp_path, "</robot>", "</robt>")
    assert_one_line_error(cli("model", "--urdf", path), "robot.urdf", "malformed XML")


def test_wrong_axis_names_the_joint(cli, tmp_path):
    path = broken_copy(tmp_path, '<joint name="knee" type="revolute">\n    <parent link="shank"/>\n    <child link="thigh"/>\n'
                       '    <origin xyz="0 0 0.1029" rpy="0 0 0"/>\n    <axis xyz="0 -1 0"/>',
                       '<joint name="knee" type="revolute">\n    <parent link="shank"/>\n    <child link="thigh"/>\n'
                       '    <origin xyz="0 0 0.1029" rpy="0 0 0"/>\n    <axis xyz="1 0 0"/>')
    assert_one_line_error(cli("model", "--urdf", path), "robot.urdf", "knee", "axis")


def test_missing_joint_is_named(cli, tmp_path):
    path = broken_copy(tmp_path, '<joint name="hip" type="revolute">', '<joint name="waist" type="revolute">')
    assert_one_line_error(cli("model", "--urdf", path), "robot.urdf", "waist")


def test_broken_chain_is_named(cli, tmp_path):
    path = broken_copy(tmp_path, '<parent link="thigh"/>\n    <child link="trunk"/>', '<parent link="shank"/>\n    <child link="trunk"/>')
    assert_one_line_error(cli("model", "--urdf", path), "robot.urdf", "hip")


def test_missing_postures_file(cli, tmp_path):
    path = tmp_path / "lonely.urdf"
    path.write_text(bundled_urdf().read_text())
    assert_one_line_error(cli("model", "--urdf", path), "lonely.postures.toml")
