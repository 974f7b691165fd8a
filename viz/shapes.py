"""The robot's primitive visual shapes (boxes, cylinders, spheres), read from the URDF with Pinocchio."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from standup.io.exceptions import InputError
from standup.model.urdf_check import captured_stderr


@dataclass(frozen=True)
class Shape:
    """One visual primitive of a link, in the frame of the joint that carries it.

    ``kind`` is 'box' (``size`` = full lengths x, y, z in m), 'cylinder' (``size`` = radius,
    length in m, axis along local z as in URDF) or 'sphere' (``size`` = radius,).
    ``joint`` is the Pinocchio joint id of the fixed-base model (0: the foot, which never moves),
    ``placement`` the 4x4 pose of the shape in that joint's frame, ``rgba`` its URDF colour.
    """

    name: str
    joint: int
    kind: str
    size: tuple
    placement: np.ndarray
    rgba: tuple


def read_shapes(model) -> tuple[list[Shape], list[str]]:
    """The visual primitives of a SagittalModel's URDF, and the names of visuals skipped because
    they are not primitives (meshes)."""
    try:
        with captured_stderr():  # assimp and urdfdom messages on meshes
            geom = pin.buildGeomFromUrdf(model.model, str(model.urdf_path), pin.GeometryType.VISUAL)
    except (RuntimeError, ValueError, OSError) as exc:
        raise InputError(model.urdf_path, f"the viewer cannot load its visual geometry "
                                          f"({str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__})") from None
    shapes, skipped = [], []
    for obj in geom.geometryObjects:
        g = obj.geometry
        kind = type(g).__name__
        if kind == "Box":
            size = tuple(float(x) for x in 2.0 * np.asarray(g.halfSide))
            kind = "box"
        elif kind == "Cylinder":
            size = (float(g.radius), 2.0 * float(g.halfLength))
            kind = "cylinder"
        elif kind == "Sphere":
            size = (float(g.radius),)
            kind = "sphere"
        else:
            skipped.append(obj.name)
            continue
        shapes.append(Shape(obj.name, int(obj.parentJoint), kind, size,
                            np.array(obj.placement.homogeneous), tuple(float(c) for c in obj.meshColor)))
    return shapes, skipped


def corners(shape: Shape) -> np.ndarray:
    """(8, 3) corners of the shape's bounding box in its joint frame (m): for framing the camera
    and placing markers in front of the robot."""
    if shape.kind == "box":
        half = np.asarray(shape.size) / 2.0
    elif shape.kind == "cylinder":
        r, length = shape.size
        half = np.array([r, r, length / 2.0])
    else:
        half = np.full(3, shape.size[0])
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    local = signs * half
    return local @ shape.placement[:3, :3].T + shape.placement[:3, 3]


def joint_placements(model, q) -> list[np.ndarray]:
    """4x4 poses (foot frame) of every joint of the fixed-base model at ``q`` (index = joint id)."""
    pin.forwardKinematics(model.model, model.data, np.asarray(q, dtype=float))
    return [np.array(model.data.oMi[j].homogeneous) for j in range(model.model.njoints)]
