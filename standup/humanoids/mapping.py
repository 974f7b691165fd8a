"""Leg mapping files (which full-robot joints are the ankle, knee and hip pitch) and posture files."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from standup.io.exceptions import InputError
from standup.io.toml_input import read_toml
from standup.model.joints import JOINTS

SIDES = ("left", "right")
FORWARD_CHOICES = ("+x", "-x")


@dataclass(frozen=True)
class MappedJoint:
    """One full-robot pitch joint standing for a sagittal joint on one side."""

    name: str
    sign: int | None = None  # +1/-1 if the file gives it (checked against the geometry), else derived
    offset_rad: float = 0.0  # full angle = offset + sign * sagittal angle


@dataclass(frozen=True)
class LegMapping:
    """What a mapping file says about a humanoid (docs/humanoids.md gives the format)."""

    source: str
    robot: str
    legs: dict[str, dict[str, MappedJoint]]  # side -> sagittal joint -> mapped joint
    forward: str = "+x"
    example_robot_data: str | None = None
    sole_frames: dict[str, str] = field(default_factory=dict)  # side -> frame on the sole plane
    heel_x_m: float | None = None  # sole edges relative to the ankle axis (m), if given
    toe_x_m: float | None = None
    rotor_srdf: str | None = None  # [drives] srdf: an SRDF whose <rotor_params> give the drives' rotor inertia


@dataclass(frozen=True)
class PostureFile:
    """Full-robot joint values held during the reduction, and optional sagittal posture overrides."""

    source: str | None
    joints: dict[str, float]  # full joint name -> rad
    sagittal: dict[str, dict[str, float]]  # 'stand' / 'crouch' -> subset of ankle, knee, hip (rad)


def shipped_mapping_path(robot: str) -> Path | None:
    """The mapping file shipped for ``robot`` (``standup/robots/<robot>.toml``), or None."""
    path = Path(str(resources.files("standup.humanoids").joinpath("robots", f"{robot}.toml")))
    return path if path.is_file() else None


def shipped_posture_path(robot: str) -> Path | None:
    """The posture file shipped for ``robot`` (``standup/robots/<robot>.posture.toml``), or None."""
    path = Path(str(resources.files("standup.humanoids").joinpath("robots", f"{robot}.posture.toml")))
    return path if path.is_file() else None


def shipped_robots() -> list[str]:
    """Names of the robots that have a shipped mapping file."""
    folder = Path(str(resources.files("standup.humanoids").joinpath("robots")))
    return sorted(p.name[: -len(".toml")] for p in folder.glob("*.toml") if not p.name.endswith(".posture.toml"))


def _number(path, key, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(path, f"'{key}' must be a number, not {value!r}")
    return float(value)


def _mapped_joint(path: Path, key: str, value) -> MappedJoint:
    if isinstance(value, str):
        return MappedJoint(value)
    if not isinstance(value, dict) or not isinstance(value.get("joint"), str):
        raise InputError(path, f"'{key}' must be a joint name or {{ joint = \"...\", sign = 1, offset = 0.0 }}")
    unknown = sorted(set(value) - {"joint", "sign", "offset"})
    if unknown:
        raise InputError(path, f"unknown key '{key}.{unknown[0]}'")
    sign = value.get("sign")
    if sign is not None and sign not in (1, -1):
        raise InputError(path, f"'{key}.sign' must be 1 or -1, not {sign!r}")
    offset = _number(path, f"{key}.offset", value.get("offset", 0.0))
    return MappedJoint(value["joint"], sign, offset)


def load_mapping(path: str | Path) -> LegMapping:
    """Read and validate a mapping file; raise InputError naming the key at fault."""
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - {"robot", "left", "right", "sole", "drives"})
    if unknown:
        raise InputError(path, f"unknown section or key '{unknown[0]}'")
    robot = data.get("robot", {})
    if not isinstance(robot, dict):
        raise InputError(path, "'robot' must be a section")
    unknown = sorted(set(robot) - {"name", "forward", "example_robot_data"})
    if unknown:
        raise InputError(path, f"unknown key 'robot.{unknown[0]}'")
    forward = robot.get("forward", "+x")
    if forward not in FORWARD_CHOICES:
        raise InputError(path, f"'robot.forward' must be one of {', '.join(FORWARD_CHOICES)}, not {forward!r}")
    legs = {}
    for side in SIDES:
        table = data.get(side)
        if not isinstance(table, dict):
            raise InputError(path, f"section [{side}] with ankle, knee and hip joint names is missing")
        unknown = sorted(set(table) - set(JOINTS))
        if unknown:
            raise InputError(path, f"unknown key '{side}.{unknown[0]}' (expected ankle, knee, hip)")
        legs[side] = {}
        for joint in JOINTS:
            if joint not in table:
                raise InputError(path, f"'{side}.{joint}' is missing (the {side} {joint} pitch joint's name)")
            legs[side][joint] = _mapped_joint(path, f"{side}.{joint}", table[joint])
    for joint in JOINTS:
        if legs["left"][joint].offset_rad != legs["right"][joint].offset_rad:
            raise InputError(path, f"'{joint}' offsets differ between the legs (the reduction needs symmetric legs)")
    sole = data.get("sole", {})
    if not isinstance(sole, dict):
        raise InputError(path, "'sole' must be a section")
    unknown = sorted(set(sole) - {"left_frame", "right_frame", "heel_x", "toe_x"})
    if unknown:
        raise InputError(path, f"unknown key 'sole.{unknown[0]}'")
    frames = {}
    if ("left_frame" in sole) != ("right_frame" in sole):
        raise InputError(path, "'sole.left_frame' and 'sole.right_frame' go together")
    for side in SIDES:
        if f"{side}_frame" in sole:
            frames[side] = str(sole[f"{side}_frame"])
    if ("heel_x" in sole) != ("toe_x" in sole):
        raise InputError(path, "'sole.heel_x' and 'sole.toe_x' go together")
    heel = _number(path, "sole.heel_x", sole["heel_x"]) if "heel_x" in sole else None
    toe = _number(path, "sole.toe_x", sole["toe_x"]) if "toe_x" in sole else None
    if heel is not None and not heel < toe:
        raise InputError(path, "'sole.heel_x' must be behind 'sole.toe_x'")
    drives = data.get("drives", {})
    if not isinstance(drives, dict):
        raise InputError(path, "'drives' must be a section")
    unknown = sorted(set(drives) - {"srdf"})
    if unknown:
        raise InputError(path, f"unknown key 'drives.{unknown[0]}' (expected srdf)")
    if "srdf" in drives and not (isinstance(drives["srdf"], str) and drives["srdf"]):
        raise InputError(path, "'drives.srdf' must be the path of an SRDF file")
    return LegMapping(
        source=str(path), robot=str(robot.get("name", path.stem)), legs=legs, forward=forward,
        example_robot_data=robot.get("example_robot_data"), sole_frames=frames, heel_x_m=heel, toe_x_m=toe,
        rotor_srdf=drives.get("srdf"))


def load_posture_file(path: str | Path | None) -> PostureFile:
    """Read a posture file ([joints] name = rad; optional [stand]/[crouch] ankle, knee, hip); None: empty."""
    if path is None:
        return PostureFile(None, {}, {})
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - {"joints", "stand", "crouch"})
    if unknown:
        raise InputError(path, f"unknown section '{unknown[0]}' (expected joints, stand, crouch)")
    joints = data.get("joints", {})
    if not isinstance(joints, dict):
        raise InputError(path, "'joints' must be a section of joint = angle (rad)")
    joints = {name: _number(path, f"joints.{name}", v) for name, v in joints.items()}
    sagittal = {}
    for name in ("stand", "crouch"):
        table = data.get(name, {})
        if not isinstance(table, dict):
            raise InputError(path, f"'{name}' must be a section")
        unknown = sorted(set(table) - set(JOINTS))
        if unknown:
            raise InputError(path, f"unknown key '{name}.{unknown[0]}' (expected ankle, knee, hip)")
        sagittal[name] = {k: _number(path, f"{name}.{k}", v) for k, v in table.items()}
    return PostureFile(str(path), joints, sagittal)
