"""Reduce a full humanoid URDF to the sagittal foot-shank-thigh-trunk chain (mass lumping with Pinocchio)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from standup.config.sections import Config, Reduce
from standup.humanoids.drives import rotor_inertia as drive_rotor_inertia
from standup.humanoids.mapping import SIDES, LegMapping, PostureFile
from standup.io.exceptions import InputError
from standup.model.joints import JOINTS, LINKS
from standup.model.urdf_check import captured_stderr, validate_urdf

#: Rotation taking the sagittal body frame (x forward, y left, z up) to the robot's root frame.
FORWARD_ROTATION = {"+x": np.eye(3), "-x": np.diag([-1.0, -1.0, 1.0])}
#: Collada files authored Y-up are turned Z-up the way ROS viewers do (+90 deg about x).
_Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass
class Segment:
    """One lumped body of the sagittal chain, in its own frame (axes parallel to the body frame)."""

    name: str
    mass: float  # kg
    com: np.ndarray  # (3,) m, y set to 0 (sagittal plane)
    inertia: np.ndarray  # (3, 3) kg m^2 about the CoM, products with y dropped
    origin: np.ndarray  # (3,) m: the frame's origin in the body frame at the reference posture
    boxes: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # (centre (3,), size (3,)) m


@dataclass
class ReducedRobot:
    """Everything the reduced URDF and its postures file need."""

    name: str
    source_urdf: str
    mapping_source: str
    segments: list[Segment]  # foot, shank, thigh, trunk
    joint_origins: np.ndarray  # (3, 3): ankle, knee, hip origin in the parent link frame (m)
    lower: np.ndarray  # (3,) rad
    upper: np.ndarray  # (3,) rad
    velocity: np.ndarray  # (3,) rad/s
    effort: np.ndarray  # (3,) N m, both legs summed
    heel_x: float  # m, sole edges in the foot frame (origin on the sole below the ankle)
    toe_x: float
    signs: dict[str, dict[str, int]]  # side -> sagittal joint -> +1/-1 (full = offset + sign * sagittal)
    offsets: dict[str, float]  # sagittal joint -> rad
    joint_names: dict[str, dict[str, str]]  # side -> sagittal joint -> full joint name
    reference_q: dict[str, float]  # full joint name -> rad held during the reduction
    full_total_mass: float  # kg, pin.computeTotalMass of the free-flyer full model
    sole_source: str  # how the sole plane and edges were found
    rotor_inertia: np.ndarray | None = None  # (3,) kg m^2, the drives' reflected rotor inertia (both legs), if known
    rotor_source: str = ""  # where it came from (``standup.humanoids.drives``)


@dataclass
class FullRobot:
    """The full humanoid loaded with Pinocchio (free-flyer root) and its geometry."""

    urdf_path: Path
    model: pin.Model
    geometry: list[tuple[str, pin.GeometryModel]]  # ('collision' | 'visual', model), possibly empty


def package_dirs_for(urdf_path: Path) -> list[str]:
    """Folders where ``package://`` mesh paths may resolve: the URDF's ancestors and example-robot-data."""
    dirs = [str(p) for p in list(urdf_path.resolve().parents)[:5]]
    try:
        from example_robot_data.utils import getModelPath

        dirs.append(str(Path(getModelPath("talos_data/robots/talos_reduced.urdf")).parents[1]))
    except (ImportError, OSError, IOError):
        pass
    return dirs


def example_robot_urdf(name: str) -> Path:
    """The URDF file of example-robot-data's robot ``name`` (from its loader, without loading meshes)."""
    try:
        from example_robot_data.robots_loader import ROBOTS
        from example_robot_data.utils import getModelPath
    except ImportError:
        raise InputError("--robot", "example-robot-data is not installed (pip install example-robot-data-loaders)") from None
    loader = ROBOTS.get(name)
    if loader is None:
        raise InputError("--robot", f"'{name}' is not an example-robot-data robot")
    if not loader.urdf_filename:
        raise InputError("--robot", f"example-robot-data's '{name}' has no URDF")
    relative = str(Path(loader.path) / loader.urdf_subpath / loader.urdf_filename)
    try:
        return (Path(getModelPath(relative)) / relative).resolve()
    except (IOError, OSError) as exc:
        raise InputError("--robot", f"cannot find {relative} ({exc})") from None


def load_full_robot(urdf_path: str | Path, geometry: bool = True) -> FullRobot:
    """Load a full humanoid URDF with a free-flyer root; its collision and visual geometry if loadable."""
    urdf_path = Path(urdf_path)
    validate_urdf(urdf_path)
    try:
        with captured_stderr():  # urdfdom's messages: the URDF was validated above
            model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise InputError(urdf_path, f"Pinocchio cannot load it ({str(exc).splitlines()[0]})") from None
    geoms = []
    if geometry:
        dirs = package_dirs_for(urdf_path)
        for kind, gtype in (("collision", pin.GeometryType.COLLISION), ("visual", pin.GeometryType.VISUAL)):
            try:
                with captured_stderr():  # assimp and urdfdom on meshes that cannot be loaded
                    geoms.append((kind, pin.buildGeomFromUrdf(model, str(urdf_path), gtype, package_dirs=dirs)))
            except (RuntimeError, ValueError, OSError):
                continue  # meshes that cannot be found: fall back to the other kind or the mapping file
    return FullRobot(urdf_path, model, geoms)


# ---------------------------------------------------------------------------- structure checks
def check_leg_chains(urdf_path: Path, mapping: LegMapping) -> None:
    """With yourdfpy, check every mapped joint exists, is revolute, and that each leg's hip is above
    its knee and the knee above its ankle. Raise InputError naming the joint."""
    import yourdfpy

    validate_urdf(urdf_path)
    try:
        urdf = yourdfpy.URDF.load(str(urdf_path), build_scene_graph=False, load_meshes=False,
                                  load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises many kinds on malformed files
        raise InputError(urdf_path, f"yourdfpy cannot read it ({exc})") from None
    joints = urdf.joint_map
    by_child = {j.child: j for j in joints.values()}
    seen: dict[str, str] = {}
    for side in SIDES:
        names = {k: mapping.legs[side][k].name for k in JOINTS}
        for key, name in names.items():
            if name not in joints:
                raise InputError(urdf_path, f"mapped joint '{name}' ({side} {key}, from {mapping.source}) is not in the URDF")
            if joints[name].type != "revolute":
                raise InputError(urdf_path, f"mapped joint '{name}' ({side} {key}) is {joints[name].type}, not revolute")
            if name in seen:
                raise InputError(urdf_path, f"joint '{name}' is mapped twice ({seen[name]} and {side} {key})")
            seen[name] = f"{side} {key}"
        for lower, upper in (("ankle", "knee"), ("knee", "hip")):
            ancestors = _ancestor_joints(joints[names[lower]], by_child)
            if names[upper] not in ancestors:
                raise InputError(urdf_path, f"the mapping does not form a leg chain: {side} {upper} joint "
                                            f"'{names[upper]}' is not above {side} {lower} joint '{names[lower]}'")


def _ancestor_joints(joint, by_child) -> list[str]:
    out, link = [], joint.parent
    while link in by_child and by_child[link].name not in out:  # (a cyclic file stops, not hangs)
        out.append(by_child[link].name)
        link = by_child[link].parent
    return out


# ------------------------------------------------------------------------------- reference pose
def reference_configuration(model: pin.Model, mapping: LegMapping, posture: PostureFile) -> tuple[np.ndarray, dict]:
    """Full configuration (free-flyer at identity) of the reduction: mapped pitch joints at their
    offsets, posture-file joints at their values, all others at 0 clipped into their limits."""
    q = pin.neutral(model)
    values = {}
    mapped = {mj.name: mj.offset_rad for side in SIDES for mj in mapping.legs[side].values()}
    for name in posture.joints:
        if not model.existJointName(name):
            raise InputError(posture.source, f"joint '{name}' is not in the robot's URDF")
        if name in mapped:
            raise InputError(posture.source, f"joint '{name}' is a mapped pitch joint; its angle comes from the sagittal posture")
    for jid in range(2, model.njoints):  # 1 is the free flyer
        joint, name = model.joints[jid], model.names[jid]
        if joint.nq == 1:
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            if name in mapped:
                value = mapped[name]
            elif name in posture.joints:
                value = posture.joints[name]
                if not lo <= value <= hi:
                    raise InputError(posture.source, f"joint '{name}' = {value} is outside its limits [{lo}, {hi}]")
            else:
                value = float(np.clip(0.0, lo, hi))
            q[joint.idx_q] = value
            values[name] = float(value)
        elif joint.nq == 2 and joint.nv == 1:  # continuous joint: (cos, sin)
            value = posture.joints.get(name, mapped.get(name, 0.0))
            q[joint.idx_q:joint.idx_q + 2] = [np.cos(value), np.sin(value)]
            values[name] = float(value)
    return q, values


def _local_axis(model: pin.Model, jid: int, q: np.ndarray) -> np.ndarray:
    """(linear, angular) motion subspace (6,) of a 1-dof joint, in the joint's own frame."""
    jac = pin.computeJointJacobian(model, model.createData(), q, jid)  # LOCAL frame of the joint
    return np.array(jac[:, model.joints[jid].idx_v])


# ------------------------------------------------------------------------------------ geometry
def _is_y_up(mesh_path: str) -> bool:
    if not mesh_path.lower().endswith(".dae"):
        return False
    try:
        with open(mesh_path, "rb") as f:
            head = f.read(65536).decode("utf-8", "ignore")
    except OSError:
        return False
    return re.search(r"<up_axis>\s*Y_UP\s*</up_axis>", head) is not None


def geometry_points(obj, placement: pin.SE3) -> np.ndarray:
    """Points (n, 3) in the root frame whose bounding box is the object's (exact for meshes, boxes,
    spheres, cylinders, capsules); empty for shapes it does not know."""
    import coal

    geo, R, c = obj.geometry, placement.rotation, placement.translation
    if isinstance(geo, coal.BVHModelBase):
        v = np.asarray(geo.vertices(), dtype=float).reshape(-1, 3) * np.asarray(obj.meshScale)
        if _is_y_up(obj.meshPath):
            v = v @ _Y_UP_TO_Z_UP.T
        return v @ R.T + c
    if isinstance(geo, coal.Box):
        h = np.asarray(geo.halfSide)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        return corners @ R.T + c
    if isinstance(geo, coal.Sphere):
        return c + geo.radius * np.vstack([np.eye(3), -np.eye(3)])
    if isinstance(geo, (coal.Cylinder, coal.Capsule)):
        axis = R[:, 2]
        ext = geo.halfLength * np.abs(axis)
        ext = ext + (geo.radius if isinstance(geo, coal.Capsule) else geo.radius * np.sqrt(np.clip(1 - axis**2, 0, 1)))
        return c + np.vstack([np.diag(ext), -np.diag(ext)])
    return np.zeros((0, 3))


def _segment_points(full: FullRobot, data: pin.Data, joint_sets: dict[str, set[int]], rot_b: np.ndarray):
    """Per group name: geometry points (body frame) of the objects attached to the group's joints,
    from the collision geometry (visual where a group has no collision geometry)."""
    out = {}
    for group, joints in joint_sets.items():
        for kind, gmodel in full.geometry:
            gdata = gmodel.createData()
            pin.updateGeometryPlacements(full.model, data, gmodel, gdata)
            pts = [geometry_points(o, gdata.oMg[i]) for i, o in enumerate(gmodel.geometryObjects) if o.parentJoint in joints]
            pts = [p for p in pts if len(p)]
            if pts:
                out[group] = (np.vstack(pts) @ rot_b, kind)  # root -> body frame (rot_b is body->root)
                break
    return out


# ----------------------------------------------------------------------------------- reduction
@dataclass
class ReferencePose:
    """The full robot at the reference posture: its kinematics, and the mapped leg joints' ids."""

    full: FullRobot
    mapping: LegMapping
    q_ref: np.ndarray  # the full configuration held during the reduction
    ref_values: dict[str, float]  # full joint name -> rad
    data: pin.Data  # forward kinematics and frames at q_ref
    ids: dict[str, dict[str, int]]  # side -> sagittal joint -> Pinocchio joint id
    rot_b: np.ndarray  # (3, 3) body -> root rotation (``FORWARD_ROTATION``)

    @property
    def model(self) -> pin.Model:
        return self.full.model

    @property
    def src(self) -> Path:
        return self.full.urdf_path


def reduce_humanoid(full: FullRobot, mapping: LegMapping, posture: PostureFile, config: Config) -> ReducedRobot:
    """Lump the full robot into foot, shank, thigh and trunk (both legs merged) at the reference posture."""
    cfg = config.reduce
    pose = pose_at_reference(full, mapping, posture)
    signs = joint_signs(pose, cfg)
    points = joint_points(pose, cfg)
    sides_sets, trunk_set = segment_joint_sets(pose)
    sole_z, heel, toe, sole_source = sole_and_edges(pose, sides_sets, points)
    segments = lumped_segments(pose, sides_sets, trunk_set, points, sole_z)
    add_viewer_boxes(pose, segments, sides_sets, trunk_set, points, heel, toe, cfg)
    offsets = {k: mapping.legs["left"][k].offset_rad for k in JOINTS}
    lower, upper, velocity, effort = reduced_limits(pose, signs, offsets)
    rotor, rotor_source = drive_rotor_inertia(full.model, mapping)
    joint_origins = np.array([
        [0.0, 0.0, points["ankle"][2] - sole_z],
        points["knee"] - points["ankle"],
        points["hip"] - points["knee"],
    ])
    return ReducedRobot(
        name=mapping.robot, source_urdf=str(full.urdf_path), mapping_source=mapping.source, segments=segments,
        joint_origins=joint_origins, lower=lower, upper=upper, velocity=velocity, effort=effort,
        heel_x=heel, toe_x=toe, signs=signs, offsets=offsets,
        joint_names={s: {k: mapping.legs[s][k].name for k in JOINTS} for s in SIDES},
        reference_q=pose.ref_values, full_total_mass=float(pin.computeTotalMass(full.model)), sole_source=sole_source,
        rotor_inertia=rotor, rotor_source=rotor_source)


def pose_at_reference(full: FullRobot, mapping: LegMapping, posture: PostureFile) -> ReferencePose:
    """Check the mapped leg chains and pose the full robot at the reference posture."""
    model = full.model
    check_leg_chains(full.urdf_path, mapping)
    ids = {side: {k: model.getJointId(mapping.legs[side][k].name) for k in JOINTS} for side in SIDES}
    q_ref, ref_values = reference_configuration(model, mapping, posture)
    data = model.createData()
    pin.forwardKinematics(model, data, q_ref)
    pin.updateFramePlacements(model, data)
    return ReferencePose(full, mapping, q_ref, ref_values, data, ids, FORWARD_ROTATION[mapping.forward])


def joint_signs(pose: ReferencePose, cfg: Reduce) -> dict[str, dict[str, int]]:
    """side -> sagittal joint -> +1/-1: each mapped joint must be a revolute joint about the lateral (pitch)
    axis (within ``[reduce] axis_tolerance_rad``); its sign is that axis' direction, checked against the mapping's."""
    model, data, ids, mapping, rot_b, src = pose.model, pose.data, pose.ids, pose.mapping, pose.rot_b, pose.src
    signs: dict[str, dict[str, int]] = {s: {} for s in SIDES}
    for side in SIDES:
        for key in JOINTS:
            jid, name = ids[side][key], mapping.legs[side][key].name
            joint = model.joints[jid]
            if joint.nq != 1:
                raise InputError(src, f"mapped joint '{name}' must be a 1-dof revolute joint")
            local = _local_axis(model, jid, pose.q_ref)
            if np.linalg.norm(local[:3]) > 1e-12 or np.linalg.norm(local[3:]) < 0.5:
                raise InputError(src, f"mapped joint '{name}' ({side} {key}) is not revolute")
            axis_b = rot_b.T @ (data.oMi[jid].rotation @ local[3:])
            if np.hypot(axis_b[0], axis_b[2]) > cfg.axis_tolerance_rad:
                raise InputError(src, f"mapped joint '{name}' ({side} {key}) turns about {np.round(axis_b, 4).tolist()} "
                                      "at the reference posture, not about the lateral (pitch) axis")
            derived = 1 if axis_b[1] > 0 else -1
            given = mapping.legs[side][key].sign
            if given is not None and given != derived:
                raise InputError(mapping.source, f"'{side}.{key}.sign' = {given} contradicts joint '{name}''s axis "
                                                 f"(the geometry gives {derived})")
            signs[side][key] = derived
    return signs


def joint_points(pose: ReferencePose, cfg: Reduce) -> dict[str, np.ndarray]:
    """Sagittal joint -> (3,) m, its point in the body frame (y = 0), the mean of the two legs, which must
    agree in the sagittal plane within ``[reduce] symmetry_tolerance_m``."""
    data, ids, mapping, rot_b = pose.data, pose.ids, pose.mapping, pose.rot_b
    points = {}
    for key in JOINTS:
        p = {side: rot_b.T @ data.oMi[ids[side][key]].translation for side in SIDES}
        gap = np.abs(p["left"][[0, 2]] - p["right"][[0, 2]]).max()
        if gap > cfg.symmetry_tolerance_m:
            raise InputError(pose.src, f"left and right {key} joints ('{mapping.legs['left'][key].name}', "
                                       f"'{mapping.legs['right'][key].name}') differ by {gap:.3g} m in the sagittal "
                                       "plane")
        mean = 0.5 * (p["left"] + p["right"])
        points[key] = np.array([mean[0], 0.0, mean[2]])
    return points


def segment_joint_sets(pose: ReferencePose) -> tuple[dict[tuple[str, str], set[int]], set[int]]:
    """The full robot's joints of each leg segment ((segment, side) -> joint ids) and of the trunk (the rest)."""
    model, ids, mapping = pose.model, pose.ids, pose.mapping
    sub = {side: {k: set(model.subtrees[ids[side][k]]) for k in JOINTS} for side in SIDES}
    if sub["left"]["hip"] & sub["right"]["hip"]:
        raise InputError(pose.src, f"left hip '{mapping.legs['left']['hip'].name}' and right hip "
                                   f"'{mapping.legs['right']['hip'].name}' share joints below them: not two legs")
    sides_sets = {}
    for side in SIDES:
        s = sub[side]
        sides_sets[("foot", side)] = s["ankle"]
        sides_sets[("shank", side)] = s["knee"] - s["ankle"]
        sides_sets[("thigh", side)] = s["hip"] - s["knee"]
    legs = sub["left"]["hip"] | sub["right"]["hip"]
    return sides_sets, set(range(1, model.njoints)) - legs


def sole_and_edges(pose: ReferencePose, sides_sets: dict, points: dict) -> tuple[float, float, float, str]:
    """(sole z in the body frame m, heel x m, toe x m relative to the ankle, how they were found): from the
    mapping's sole frames and edges, else from the feet's geometry; the sole must lie below the ankle axis."""
    full, mapping, rot_b, src = pose.full, pose.mapping, pose.rot_b, pose.src
    foot_points = _segment_points(full, pose.data, {side: sides_sets[("foot", side)] for side in SIDES}, rot_b)
    sole_z, sole_source = _sole_height(full.model, pose.data, mapping, foot_points, rot_b, src)
    if mapping.heel_x_m is not None:
        heel, toe = mapping.heel_x_m, mapping.toe_x_m
        sole_source += "; edges from the mapping file"
    else:
        if len(foot_points) < 2:
            raise InputError(src, "no foot geometry could be loaded to find the sole edges; give sole.heel_x and "
                                  "sole.toe_x (m, relative to the ankle axis) in the mapping file")
        xs = np.concatenate([foot_points[s][0][:, 0] for s in SIDES])
        heel, toe = float(xs.min() - points["ankle"][0]), float(xs.max() - points["ankle"][0])
        sole_source += f"; edges from the feet's {foot_points['left'][1]} geometry"
    ankle_height = points["ankle"][2] - sole_z
    if not ankle_height > 0:
        raise InputError(src, f"the sole lies {-ankle_height:.3g} m above the ankle axis: wrong sole frame or geometry")
    return sole_z, heel, toe, sole_source


def lumped_segments(pose: ReferencePose, sides_sets: dict, trunk_set: set[int], points: dict,
                    sole_z: float) -> list[Segment]:
    """Foot, shank, thigh and trunk, each the summed spatial inertia of its joints' bodies (both legs),
    in a frame at its joint (the foot's on the sole below the ankle), with the lateral parts dropped."""
    model, data = pose.model, pose.data
    origins = {
        "foot": np.array([points["ankle"][0], 0.0, sole_z]), "shank": points["ankle"],
        "thigh": points["knee"], "trunk": points["hip"],
    }
    body_from_root = pin.SE3(pose.rot_b.T, np.zeros(3))
    segments = []
    for name in LINKS:
        joints = trunk_set if name == "trunk" else sides_sets[(name, "left")] | sides_sets[(name, "right")]
        total = pin.Inertia.Zero()
        for jid in joints:
            total += body_from_root.act(data.oMi[jid].act(model.inertias[jid]))
        local = pin.SE3(np.eye(3), -origins[name]).act(total)
        if not local.mass > 0:
            raise InputError(pose.src, f"the {name} segment has no mass: check the mapping")
        com = np.array(local.lever)
        inertia = np.array(local.inertia)
        com[1] = 0.0
        inertia[0, 1] = inertia[1, 0] = inertia[1, 2] = inertia[2, 1] = 0.0
        segments.append(Segment(name, float(local.mass), com, inertia, origins[name]))
    return segments


def add_viewer_boxes(pose: ReferencePose, segments: list[Segment], sides_sets: dict, trunk_set: set[int],
                     points: dict, heel: float, toe: float, cfg: Reduce) -> None:
    """Give each segment its viewer boxes (m, in its frame): the bounds of its geometry per leg, else a thin
    box along its joints (``[reduce] fallback_half_width_m``); the feet span the sole from heel to toe."""
    data, ids, rot_b = pose.data, pose.ids, pose.rot_b
    groups = {f"{n}_{s}": sides_sets[(n, s)] for n in ("foot", "shank", "thigh") for s in SIDES}
    groups["trunk"] = trunk_set
    pts = _segment_points(pose.full, data, groups, rot_b)
    for seg in segments:
        keys = ["trunk"] if seg.name == "trunk" else [f"{seg.name}_{s}" for s in SIDES]
        for key in keys:
            if key in pts:
                p = pts[key][0] - seg.origin
                lo, hi = p.min(axis=0), p.max(axis=0)
            else:
                lateral = 0.0 if key == "trunk" else float((rot_b.T @ data.oMi[ids[key.rsplit('_', 1)[1]]['ankle']].translation)[1])
                lo, hi = _fallback_box(seg, points, lateral, cfg.fallback_half_width_m)
            if seg.name == "foot":
                lo[0], hi[0], lo[2] = heel, toe, 0.0
            seg.boxes.append((0.5 * (lo + hi), np.maximum(hi - lo, 1e-4)))


def reduced_limits(pose: ReferencePose, signs: dict, offsets: dict) -> tuple[np.ndarray, ...]:
    """(lower rad, upper rad, velocity rad/s, effort N m) (3,) each of the reduced joints (reduced = sign *
    (full - offset)), both legs: the ranges intersected, the slower speed, the efforts summed."""
    model, ids, mapping, src = pose.model, pose.ids, pose.mapping, pose.src
    lower, upper, velocity, effort = (np.zeros(3) for _ in range(4))
    for i, key in enumerate(JOINTS):
        los, his, vels, effs = [], [], [], []
        for side in SIDES:
            jid, name = ids[side][key], mapping.legs[side][key].name
            jq, jv = model.joints[jid].idx_q, model.joints[jid].idx_v
            lo, hi = model.lowerPositionLimit[jq] - offsets[key], model.upperPositionLimit[jq] - offsets[key]
            if signs[side][key] < 0:
                lo, hi = -hi, -lo
            vel, eff = model.velocityLimit[jv], model.effortLimit[jv]
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi and abs(hi - lo) < 1e3):
                raise InputError(src, f"mapped joint '{name}' has no usable position limits")
            if not (np.isfinite(vel) and vel > 0 and np.isfinite(eff) and eff > 0 and vel < 1e10 and eff < 1e10):
                raise InputError(src, f"mapped joint '{name}' has no usable velocity or effort limit")
            los.append(lo), his.append(hi), vels.append(vel), effs.append(eff)
        lower[i], upper[i], velocity[i], effort[i] = max(los), min(his), min(vels), sum(effs)
        if not lower[i] < upper[i]:
            raise InputError(src, f"the left and right {key} ranges do not overlap")
    return lower, upper, velocity, effort


def _sole_height(model, data, mapping, foot_points, rot_b, src) -> tuple[float, str]:
    """z (body frame) of the sole plane: the mapping's sole frames, else the feet's lowest geometry point."""
    if mapping.sole_frames:
        zs = []
        for side, frame in mapping.sole_frames.items():
            if not model.existFrame(frame):
                raise InputError(src, f"sole frame '{frame}' (from {mapping.source}) is not in the URDF")
            zs.append((rot_b.T @ data.oMf[model.getFrameId(frame)].translation)[2])
        return float(np.mean(zs)), "sole plane from the frames " + ", ".join(mapping.sole_frames.values())
    if len(foot_points) < 2:
        raise InputError(src, "no foot geometry could be loaded to find the sole; give sole.left_frame and "
                              "sole.right_frame (frames on the soles) in the mapping file")
    z = float(np.mean([foot_points[s][0][:, 2].min() for s in SIDES]))
    return z, f"sole plane at the feet's lowest {foot_points['left'][1]} geometry point"


def _fallback_box(seg: Segment, points: dict, lateral_y: float, half_width: float):
    """(low, high) corners of a thin box along the segment's joints, for a segment without geometry."""
    ends = {"foot": ("ankle", "ankle"), "shank": ("ankle", "knee"), "thigh": ("knee", "hip"), "trunk": ("hip", "hip")}[seg.name]
    a, b = points[ends[0]] - seg.origin, points[ends[1]] - seg.origin
    lo, hi = np.minimum(a, b) - half_width, np.maximum(a, b) + half_width
    if seg.name == "trunk":
        hi[2] = max(hi[2], 2 * seg.com[2])
    lo[1], hi[1] = lateral_y - half_width, lateral_y + half_width
    return lo, hi

