"""URDF validation: unreadable, negative or non-finite numbers, bad axes and broken trees are bad
input with one line naming the file and the element, before Pinocchio or urdfdom see the file."""

from __future__ import annotations

import re
import shutil

import pytest
from conftest import REPO, run_cli

from standup.io.exceptions import InputError
from standup.model.urdf_check import validate_urdf

BUNDLED = REPO / "urdf" / "nao_sagittal.urdf"


def broken(tmp_path, old: str, new: str, count: int = 1):
    """A copy of the bundled URDF (with its postures file) with ``old`` replaced by ``new``."""
    text = BUNDLED.read_text()
    assert old in text, old
    path = tmp_path / "broken.urdf"
    path.write_text(text.replace(old, new, count))
    shutil.copy(REPO / "urdf" / "nao_sagittal.postures.toml", tmp_path / "broken.postures.toml")
    return path


TRUNK_MASS = '<mass value="3.311202"/>'
CASES = [
    (TRUNK_MASS, '<mass value="heavy"/>', ["link 'trunk'", "mass", "heavy"]),
    (TRUNK_MASS, '<mass value="-3.3"/>', ["link 'trunk'", "negative mass"]),
    (TRUNK_MASS, '<mass value="nan"/>', ["link 'trunk'", "finite"]),
    (TRUNK_MASS, '<mass value="1e999"/>', ["link 'trunk'", "finite"]),
    (TRUNK_MASS, '<mass/>', ["link 'trunk'", "value"]),
    ('<axis xyz="0 -1 0"/>', '<axis xyz="0 0 0"/>', ["joint 'ankle'", "zero vector"]),
    ('<axis xyz="0 -1 0"/>', '<axis xyz="0 -1"/>', ["joint 'ankle'", "3 number"]),
    ('<axis xyz="0 -1 0"/>', '<axis xyz="x y z"/>', ["joint 'ankle'", "not a finite number"]),
    ('<parent link="foot"/>', '', ["joint 'ankle'", "no <parent"]),
    ('<parent link="foot"/>', '<parent link="nowhere"/>', ["joint 'ankle'", "'nowhere' is not defined"]),
    ('ixx="0.0004708613337"', 'ixx="-1"', ["link 'foot'", "negative moment of inertia"]),
    ('type="revolute"', 'type="wobbly"', ["wobbly"]),
    ('<link name="shank"', '<link name="foot"', ["link 'foot'", "defined twice"]),
    ('<joint name="knee"', '<joint name="ankle"', ["joint 'ankle'", "defined twice"]),
    ('<joint name="knee"', '<joint', ["<joint> has no name"]),
]


@pytest.mark.parametrize("old, new, words", CASES)
def test_bad_urdf_numbers_and_trees_are_refused_naming_the_element(tmp_path, old, new, words):
    path = broken(tmp_path, old, new)
    with pytest.raises(InputError) as err:
        validate_urdf(path)
    message = str(err.value)
    assert message.startswith(str(path)) and "\n" not in message
    for w in words:
        assert w in message, message


def test_the_bundled_and_example_robot_urdfs_are_valid():
    validate_urdf(BUNDLED)
    from standup.humanoids.reduce import example_robot_urdf

    for name in ("talos", "icub", "romeo", "g1"):  # what `standup reduce --robot` loads
        validate_urdf(example_robot_urdf(name))


@pytest.mark.parametrize("command", [["model"], ["check", str(REPO / "docs" / "reproduce_nao" / "route_4s.csv")]])
def test_cli_unreadable_trunk_mass_is_exit_2_with_one_line_and_no_urdfdom_noise(tmp_path, command):
    path = broken(tmp_path, TRUNK_MASS, '<mass value="heavy"/>')
    out = run_cli(*command, "--urdf", path, timeout=120)
    assert out.returncode == 2, out.stdout + out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert str(path) in lines[0] and "trunk" in lines[0]
    assert "Total mass" not in out.stdout and not re.search(r"urdf_parser|Error:", out.stderr)


def test_a_chain_link_without_mass_is_refused(tmp_path):
    from standup.model.sagittal import SagittalModel

    text = BUNDLED.read_text()
    start = text.index("<inertial>", text.index('<link name="trunk"'))
    end = text.index("</inertial>", start) + len("</inertial>")
    path = broken(tmp_path, text[start:end], "")
    with pytest.raises(InputError, match="link 'trunk' of the chain has no mass"):
        SagittalModel(path)


def test_preview_of_a_urdf_whose_mesh_cannot_be_loaded_is_exit_2_with_one_line(tmp_path):
    path = broken(tmp_path, '<geometry><box size="0.1005 0.0598 0.027066"/></geometry>',
                  '<geometry><mesh filename="missing.stl"/></geometry>')
    out = run_cli("preview", REPO / "docs" / "reproduce_nao" / "route_4s.csv", "--urdf", path,
                  "--html", tmp_path / "p.html", timeout=120)
    assert out.returncode == 2, out.stderr
    line, = out.stderr.strip().splitlines()
    assert str(path) in line and "missing.stl" in line
    assert not (tmp_path / "p.html").exists()
