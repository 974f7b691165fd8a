"""The sagittal model's planar joints, in the order of its state vector q (rad)."""

#: The planar joints: q = (ankle, knee, hip), angles in rad.
JOINTS = ("ankle", "knee", "hip")
