"""The sagittal model's vocabulary: its planar joints (the order of the state q, rad) and its links."""

#: The planar joints: q = (ankle, knee, hip), angles in rad.
JOINTS = ("ankle", "knee", "hip")
#: The chain's links from the ground up (the sagittal URDF's link names); joint k joins link k to link k + 1.
LINKS = ("foot", "shank", "thigh", "trunk")
