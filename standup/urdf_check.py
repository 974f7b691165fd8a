"""Validate that a URDF is a sagittal 3-joint chain (foot, shank, thigh, trunk; ankle, knee, hip)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from standup.exceptions import InputError

JOINT_NAMES = ("ankle", "knee", "hip")
EDGE_FRAMES = ("heel", "toe")
PITCH_AXIS = np.array([0.0, -1.0, 0.0])
_TOL = 1e-9


@dataclass(frozen=True)
class ChainLayout:
    """What the URDF says about the chain: link names root first, and the sole edges' x (m)."""

    links: tuple[str, str, str, str]
    heel_x: float
    toe_x: float


def _vec(elem, attr: str, default: str = "0 0 0") -> np.ndarray:
    text = elem.get(attr, default) if elem is not None else default
    return np.array([float(v) for v in text.split()])


def check_sagittal_urdf(path: str | Path) -> ChainLayout:
    """Parse ``path`` and check the sagittal chain; raise InputError naming what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "no such URDF file")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputError(path, f"malformed XML ({exc})") from None
    if root.tag != "robot":
        raise InputError(path, f"not a URDF: the root element is <{root.tag}>, not <robot>")
    joints = {j.get("name"): j for j in root.findall("joint")}
    moving = [n for n, j in joints.items() if j.get("type") not in ("fixed",)]
    extra = sorted(set(moving) - set(JOINT_NAMES))
    if extra:
        raise InputError(path, f"not a 3-joint sagittal chain: unexpected moving joint '{extra[0]}'")
    for name in JOINT_NAMES:
        if name not in joints:
            raise InputError(path, f"not a 3-joint sagittal chain: joint '{name}' is missing")
    children = {j.find("child").get("link"): j for j in joints.values() if j.find("child") is not None}
    link_names = [lk.get("name") for lk in root.findall("link")]
    roots = [n for n in link_names if n not in children]
    if len(roots) != 1:
        raise InputError(path, f"expected one root link (the foot), found {roots}")
    chain = [roots[0]]
    for name in JOINT_NAMES:
        j = joints[name]
        if j.get("type") != "revolute":
            raise InputError(path, f"joint '{name}' must be revolute, not {j.get('type')}")
        parent = j.find("parent").get("link")
        if parent != chain[-1]:
            raise InputError(path, f"joint '{name}' hangs from '{parent}', expected '{chain[-1]}' (chain foot-ankle-knee-hip)")
        axis = _vec(j.find("axis"), "xyz", "1 0 0")
        if np.linalg.norm(axis) == 0 or not np.allclose(axis / np.linalg.norm(axis), PITCH_AXIS, atol=1e-6):
            raise InputError(path, f"joint '{name}' axis is {axis.tolist()}, expected pitch about -y [0, -1, 0]")
        origin = j.find("origin")
        if np.any(np.abs(_vec(origin, "rpy")) > _TOL):
            raise InputError(path, f"joint '{name}' origin must not rotate the frame (rpy 0 0 0)")
        if abs(_vec(origin, "xyz")[1]) > _TOL:
            raise InputError(path, f"joint '{name}' origin leaves the sagittal plane (y != 0)")
        if j.find("limit") is None:
            raise InputError(path, f"joint '{name}' has no <limit>")
        chain.append(j.find("child").get("link"))
    edges = {}
    for frame in EDGE_FRAMES:
        j = next((j for j in joints.values() if j.find("child") is not None and j.find("child").get("link") == frame), None)
        if j is None or j.get("type") != "fixed" or j.find("parent").get("link") != chain[0]:
            raise InputError(path, f"needs a '{frame}' frame fixed to the root link '{chain[0]}' (the sole edge)")
        xyz = _vec(j.find("origin"), "xyz")
        if abs(xyz[2]) > _TOL:
            raise InputError(path, f"the '{frame}' frame must lie on the sole plane z=0 of '{chain[0]}'")
        edges[frame] = float(xyz[0])
    if not edges["heel"] < edges["toe"]:
        raise InputError(path, "the heel frame must lie behind the toe frame")
    return ChainLayout(tuple(chain), edges["heel"], edges["toe"])
