"""The bundled URDF: valid for urdfdom, Pinocchio and yourdfpy, reproducible, and true to the NAO numbers."""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess

import numpy as np
import pytest
from conftest import REFERENCE_PARAMS, REPO

from standup.model.sagittal import bundled_urdf


def load_generator():
    spec = importlib.util.spec_from_file_location("gen", REPO / "urdf" / "generate_nao_sagittal.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="check_urdf (Debian liburdfdom-tools) not installed")
def test_passes_check_urdf():
    out = subprocess.run(["check_urdf", str(bundled_urdf())], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "Successfully Parsed XML" in out.stdout


def test_loads_in_yourdfpy_with_primitive_shapes():
    import yourdfpy

    robot = yourdfpy.URDF.load(str(bundled_urdf()), load_meshes=False, build_scene_graph=False)
    assert [j for j in robot.actuated_joint_names] == ["ankle", "knee", "hip"]
    for link in ("foot", "shank", "thigh", "trunk"):
        shapes = robot.link_map[link].visuals
        assert shapes and all(v.geometry.box is not None or v.geometry.cylinder is not None for v in shapes)


def test_committed_files_equal_a_fresh_generation():
    gen = load_generator()
    urdf, postures = gen.build(json.loads(REFERENCE_PARAMS.read_text()))
    assert urdf == (REPO / "urdf" / "nao_sagittal.urdf").read_text()
    assert postures == (REPO / "urdf" / "nao_sagittal.postures.toml").read_text()


def test_merged_segments_match_reference_planar_values(nao):
    ref = json.loads(REFERENCE_PARAMS.read_text())["planar_4link_V50_derived"]
    heights = {"foot": 0.04511, "shank": 0.1029, "thigh": 0.1}  # distal joint to proximal NAO frame
    for i, seg in enumerate(("foot", "shank", "thigh")):
        mass, com, inertia = nao.link_inertia(i)
        assert mass == pytest.approx(ref[seg]["mass_kg"], abs=1e-12)
        assert com[0] == pytest.approx(ref[seg]["com_x_m"], abs=1e-9)
        assert com[2] == pytest.approx(ref[seg]["com_z_m"] + heights[seg], abs=1e-9)
        assert inertia[1, 1] == pytest.approx(ref[seg]["Iyy_com_kgm2"], rel=1e-8)
        assert np.all(np.linalg.eigvalsh(inertia) > 0)
    trunk = ref["trunk_by_posture"]["Stand"]
    mass, com, inertia = nao.link_inertia(3)
    assert (mass, com[0], com[2]) == pytest.approx((trunk["mass_kg"], trunk["com_x_m"], trunk["com_z_m"]), abs=1e-9)
    assert inertia[1, 1] == pytest.approx(trunk["Iyy_com_kgm2"], rel=1e-8)


def test_effort_limit_is_two_motors_per_merged_joint(nao):
    ref = json.loads(REFERENCE_PARAMS.read_text())["joint_limits_urdf_V50"]
    for i, nao_joint in enumerate(("LAnklePitch", "LKneePitch", "LHipPitch")):
        assert nao.limits.effort[i] == pytest.approx(2 * ref[nao_joint]["effort_Nm"])
        assert nao.limits.lower[i] == pytest.approx(ref[nao_joint]["lower_rad"])
        assert nao.limits.upper[i] == pytest.approx(ref[nao_joint]["upper_rad"])


def test_sole_edges_are_the_fsr_extremes(nao):
    sole = json.loads(REFERENCE_PARAMS.read_text())["lengths_m"]["foot_sole_points_in_ankle_frame_m"]
    assert nao.heel_x == pytest.approx(sole["FSR_rear_x"][0])
    assert nao.toe_x == pytest.approx(sole["FSR_front_x"])
