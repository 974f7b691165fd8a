"""The sagittal robot as a stick figure (sole, ankle, knee, hip, head, CoM) drawn with matplotlib."""

from __future__ import annotations

import numpy as np

#: Point order of ``StickFigure.points``: the foot frame's origin on the sole, then the joint axes and the head.
POINTS = ("sole", "ankle", "knee", "hip", "head")


class StickFigure:
    """Where the stick figure's points are for a SagittalModel: joint axes by forward kinematics,
    the head at the centre of the trunk's visual farthest from the hip (the URDF's head box), or,
    without trunk visuals, twice the trunk's CoM lever from the hip."""

    def __init__(self, model):
        import pinocchio as pin

        self.model = model
        trunk = model.model.njoints - 1
        geom = pin.buildGeomFromUrdf(model.model, str(model.urdf_path), pin.GeometryType.VISUAL)
        centres = [np.array(o.placement.translation) for o in geom.geometryObjects if o.parentJoint == trunk]
        if centres:
            self.head_local = max(centres, key=lambda c: float(np.linalg.norm(c)))
        else:
            self.head_local = 2.0 * np.array(model.model.inertias[trunk].lever)
        self._trunk = trunk

    def points(self, q) -> np.ndarray:
        """(5, 2) array (x, z) in m, foot frame, of POINTS at joint angles ``q`` (rad)."""
        m = self.model
        joints = m.joint_positions(q)  # runs forward kinematics on m.data
        head = m.data.oMi[self._trunk].act(self.head_local)[[0, 2]]
        return np.vstack([[0.0, 0.0], joints, head])

    def window(self, aspect: float, pad: float = 0.1) -> tuple[float, float, float, float]:
        """(x0, x1, z0, z1) in m: a view of width/height ``aspect`` that holds the sole and any
        posture (the chain's reach around the ankle), with ``pad`` of the reach around it."""
        m = self.model
        pts = self.points(np.zeros(3))
        ankle = pts[1]
        reach = float(np.sum(np.linalg.norm(np.diff(pts[1:], axis=0), axis=1)))
        x0, x1 = min(m.heel_x, ankle[0] - reach), max(m.toe_x, ankle[0] + reach)
        z0, z1 = 0.0, ankle[1] + reach
        x0, x1, z0, z1 = x0 - pad * reach, x1 + pad * reach, z0 - pad * reach, z1 + pad * reach
        width, height = x1 - x0, z1 - z0
        if width / height < aspect:
            grow = (aspect * height - width) / 2.0
            x0, x1 = x0 - grow, x1 + grow
        else:
            grow = (width / aspect - height) / 2.0
            z0, z1 = z0 - grow, z1 + grow
        return x0, x1, z0, z1


def draw_stick(ax, figure: StickFigure, q, colour, com_colour=None, sole_colour="k", lw: float = 3.0,
               markers: bool = True, alpha: float = 1.0, label: str | None = None, offset_x: float = 0.0) -> None:
    """Draw the sole (heel to toe), the chain sole-ankle-knee-hip-head, knee/hip/head markers and the
    CoM (a square) of posture ``q`` into a matplotlib Axes, shifted ``offset_x`` (m) along x."""
    m = figure.model
    pts = figure.points(q) + np.array([offset_x, 0.0])
    ax.plot([m.heel_x + offset_x, m.toe_x + offset_x], [0.0, 0.0], "-", color=sole_colour, lw=2 * lw,
            solid_capstyle="butt")
    ax.plot(pts[:, 0], pts[:, 1], "-", color=colour, lw=lw, alpha=alpha, label=label, solid_capstyle="round")
    if markers:
        ax.plot(pts[2:4, 0], pts[2:4, 1], "o", color=colour, ms=2.2 * lw, alpha=alpha)  # knee, hip
        ax.plot(pts[4, 0], pts[4, 1], "o", color=colour, ms=4.0 * lw, alpha=alpha)  # head
    com = m.com(q)
    ax.plot(com[0] + offset_x, com[1], "s", color=com_colour or colour, ms=2.5 * lw, alpha=alpha,
            markeredgecolor="k", markeredgewidth=0.5)
