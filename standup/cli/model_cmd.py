"""``standup model``: the sagittal model's links, joints, mass, and CoM and ZMP at its postures."""

from __future__ import annotations

import json

import numpy as np

from standup.model.describe import describe, format_tables
from standup.model.sagittal import SagittalModel


def add_parser(sub) -> None:
    p = sub.add_parser("model", help="show the sagittal model (links, joints, CoM and ZMP at Crouch and Stand)")
    p.add_argument("--urdf", help="a sagittal URDF (default: the bundled NAO)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(func=run)


def run(args) -> int:
    model = SagittalModel(args.urdf)
    info = describe(model)
    if args.json:
        print(json.dumps(info, indent=2, default=lambda o: np.asarray(o).tolist()))
    else:
        print(format_tables(info))
    return 0
